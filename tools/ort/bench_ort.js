#!/usr/bin/env node
// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// ONNX Runtime side of perf/compare_peers.sh: a timing server with the protocol of
// tstdepth_bench (modules/tstdepth/samples/tstdepth_bench.cpp), one line each way:
//   load KEY MODEL H W   ->  ok          (a 1 x 3 x H x W float32 input, random values)
//   run KEY ITERS        ->  ms T1 T2 ...
//   quit
//   node tools/ort/bench_ort.js [--threads 2]
// CPU execution provider, all graph optimisations, intra-op threads as given, one inter-op thread.
'use strict';

const path = require('path');
const readline = require('readline');

async function main() {
  const args = process.argv.slice(2);
  let threads = 2;
  for (let i = 0; i < args.length; i++) if (args[i] === '--threads') threads = parseInt(args[++i], 10);
  const ort = require('onnxruntime-node');
  const sessions = new Map();
  const rl = readline.createInterface({ input: process.stdin, terminal: false });
  for await (const line of rl) {
    const f = line.trim().split(/\s+/);
    if (!f[0] || f[0] === 'quit') break;
    try {
      if (f[0] === 'load') {
        const [, key, model, hs, ws] = f;
        const h = parseInt(hs, 10), w = parseInt(ws, 10);
        const opts = { executionProviders: ['cpu'], graphOptimizationLevel: 'all',
                       intraOpNumThreads: threads, interOpNumThreads: 1, executionMode: 'sequential' };
        const session = await ort.InferenceSession.create(path.resolve(model), opts);
        const data = new Float32Array(3 * h * w);
        let s = 12345;
        for (let i = 0; i < data.length; i++) { s = (s * 1103515245 + 12345) % 2147483648; data[i] = s / 2147483648 * 4 - 2; }
        const feeds = {};
        feeds[session.inputNames[0]] = new ort.Tensor('float32', data, [1, 3, h, w]);
        await session.run(feeds);
        sessions.set(key, { session, feeds });
        console.log('ok');
      } else if (f[0] === 'run') {
        const e = sessions.get(f[1]);
        const n = parseInt(f[2], 10);
        if (!e || !(n > 0)) throw new Error("run: unknown key '" + f[1] + "' or ITERS <= 0");
        const times = [];
        for (let i = 0; i < n; i++) {
          const t0 = process.hrtime.bigint();
          await e.session.run(e.feeds);
          times.push((Number(process.hrtime.bigint() - t0) / 1e6).toFixed(3));
        }
        console.log('ms ' + times.join(' '));
      } else {
        throw new Error("unknown command '" + f[0] + "'");
      }
    } catch (err) {
      console.log('error ' + String(err && err.message || err).replace(/\n/g, ' '));
    }
  }
}

main().catch(e => { console.error(String(e && e.stack || e)); process.exit(1); });
