#include "opencv2/ts/perf_stats.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace perf {

SampleStats computeStats(const std::vector<double>& samplesMs) {
  SampleStats s;
  s.samples = samplesMs.size();
  if (samplesMs.empty()) return s;
  std::vector<double> sorted(samplesMs);
  std::sort(sorted.begin(), sorted.end());
  const size_t n = sorted.size();
  s.min = sorted.front();
  s.max = sorted.back();
  s.median = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
  double sum = 0;
  for (double v : sorted) sum += v;
  s.mean = sum / n;
  double sq = 0;
  for (double v : sorted) sq += (v - s.mean) * (v - s.mean);
  s.stddev = std::sqrt(sq / n);
  return s;
}

std::string formatPerfStat(const SampleStats& s) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "(samples=%zu   mean=%.3f   median=%.3f   min=%.3f   stddev=%.3f (%.1f%%))",
                s.samples, s.mean, s.median, s.min, s.stddev, s.mean > 0 ? 100.0 * s.stddev / s.mean : 0.0);
  return buf;
}

}  // namespace perf
