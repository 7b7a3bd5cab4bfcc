# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Plain-text progress bar (no tqdm): redraws one line on a terminal, else prints a line every
``interval`` seconds and at the end, so logs stay readable."""

import sys
import time


def _fmt_time(s):
    s = int(max(0, s))
    h, m = divmod(s, 3600)
    m, s = divmod(m, 60)
    return "%d:%02d:%02d" % (h, m, s) if h else "%02d:%02d" % (m, s)


class Progress:
    def __init__(self, total, desc="", start=0, stream=None, interval=30.0, width=24, enabled=True):
        self.total, self.desc, self.n0, self.n = total, desc, start, start
        self.stream = stream or sys.stderr
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.interval, self.width, self.enabled = interval, width, enabled
        self.t0 = self.last = time.time()
        self.line_len = 0

    def update(self, n=None, **fields):
        self.n = self.n + 1 if n is None else n
        now = time.time()
        done = self.n >= self.total
        if not self.enabled or not (self.tty or done or now - self.last >= self.interval):
            return
        if self.tty and not done and now - self.last < 0.2:
            return
        self.last = now
        rate = (self.n - self.n0) / max(1e-9, now - self.t0)
        eta = (self.total - self.n) / rate if rate > 0 else 0.0
        frac = self.n / max(1, self.total)
        bar = "#" * int(frac * self.width) + "-" * (self.width - int(frac * self.width))
        extra = " ".join("%s %s" % (k, v if isinstance(v, str) else "%.4g" % v) for k, v in fields.items())
        line = "%s [%s] %d/%d %s<%s %s" % (self.desc, bar, self.n, self.total, _fmt_time(now - self.t0),
                                          _fmt_time(eta), extra)
        if self.tty:
            self.stream.write("\r" + line + " " * max(0, self.line_len - len(line)))
            self.line_len = len(line)
            if done:
                self.stream.write("\n")
        else:
            self.stream.write(line + "\n")
        self.stream.flush()

    def close(self):
        if self.enabled and self.tty and self.n < self.total:
            self.stream.write("\n")
            self.stream.flush()
