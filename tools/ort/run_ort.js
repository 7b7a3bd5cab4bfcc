#!/usr/bin/env node
// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Runs an ONNX model with ONNX Runtime (onnxruntime-node) on .npy inputs and writes the first
// output of each as .npy; several INPUT OUTPUT pairs share one session (loaded once).
//   node tools/ort/run_ort.js MODEL INPUT.npy OUTPUT.npy [INPUT2.npy OUTPUT2.npy ...] [--threads N]
// Only little-endian float32 C-order .npy (format v1.0/2.0) is read and v1.0 is written.
'use strict';

const fs = require('fs');
const path = require('path');

function readNpy(file) {
  const buf = fs.readFileSync(file);
  const magic = Buffer.from([0x93, 0x4e, 0x55, 0x4d, 0x50, 0x59]);
  if (buf.length < 10 || !buf.subarray(0, 6).equals(magic)) throw new Error(file + ': not a .npy file');
  const major = buf[6];
  let headerLen, offset;
  if (major === 1) { headerLen = buf.readUInt16LE(8); offset = 10; }
  else if (major === 2 || major === 3) { headerLen = buf.readUInt32LE(8); offset = 12; }
  else throw new Error(file + ': unsupported .npy version ' + major);
  const header = buf.toString('latin1', offset, offset + headerLen);
  const descr = /'descr'\s*:\s*'([^']*)'/.exec(header);
  const fortran = /'fortran_order'\s*:\s*(True|False)/.exec(header);
  const shapeM = /'shape'\s*:\s*\(([^)]*)\)/.exec(header);
  if (!descr || !fortran || !shapeM) throw new Error(file + ': bad .npy header ' + header);
  if (descr[1] !== '<f4') throw new Error(file + ': dtype ' + descr[1] + ' (need <f4)');
  if (fortran[1] !== 'False') throw new Error(file + ': Fortran order not supported');
  const shape = shapeM[1].split(',').map(s => s.trim()).filter(s => s.length).map(Number);
  const count = shape.reduce((a, b) => a * b, 1);
  const start = offset + headerLen;
  if (buf.length - start < 4 * count) throw new Error(file + ': truncated data');
  const data = new Float32Array(count);
  for (let i = 0; i < count; i++) data[i] = buf.readFloatLE(start + 4 * i);
  return { shape, data };
}

function writeNpy(file, shape, data) {
  const shapeStr = shape.length === 1 ? '(' + shape[0] + ',)' : '(' + shape.join(', ') + ')';
  let header = "{'descr': '<f4', 'fortran_order': False, 'shape': " + shapeStr + ', }';
  const total = 10 + header.length + 1;
  header += ' '.repeat((64 - (total % 64)) % 64) + '\n';
  const pre = Buffer.alloc(10);
  Buffer.from([0x93, 0x4e, 0x55, 0x4d, 0x50, 0x59, 1, 0]).copy(pre, 0);
  pre.writeUInt16LE(header.length, 8);
  const body = Buffer.alloc(4 * data.length);
  for (let i = 0; i < data.length; i++) body.writeFloatLE(data[i], 4 * i);
  fs.writeFileSync(file, Buffer.concat([pre, Buffer.from(header, 'latin1'), body]));
}

async function main() {
  const args = process.argv.slice(2);
  let threads = 0;
  const pos = [];
  for (let i = 0; i < args.length; i++) {
    if (args[i] === '--threads') threads = parseInt(args[++i], 10);
    else pos.push(args[i]);
  }
  if (pos.length < 3 || pos.length % 2 !== 1) {
    console.error('usage: run_ort.js MODEL INPUT.npy OUTPUT.npy [INPUT2.npy OUTPUT2.npy ...] [--threads N]');
    process.exit(2);
  }
  const modelPath = pos[0];
  let ort;
  try { ort = require('onnxruntime-node'); } catch (e) {
    console.error('onnxruntime-node not installed: cd ' + __dirname +
                  ' && ONNXRUNTIME_NODE_INSTALL=skip npm install');
    process.exit(3);
  }
  const opts = { executionProviders: ['cpu'], graphOptimizationLevel: 'all' };
  if (threads > 0) { opts.intraOpNumThreads = threads; opts.interOpNumThreads = 1; }
  const session = await ort.InferenceSession.create(path.resolve(modelPath), opts);
  for (let i = 1; i < pos.length; i += 2) {
    const x = readNpy(pos[i]);
    const feeds = {};
    feeds[session.inputNames[0]] = new ort.Tensor('float32', x.data, x.shape);
    const t0 = process.hrtime.bigint();
    const res = await session.run(feeds);
    const ms = Number(process.hrtime.bigint() - t0) / 1e6;
    const y = res[session.outputNames[0]];
    writeNpy(pos[i + 1], y.dims.map(Number), y.data);
    console.log(session.outputNames[0] + ' ' + JSON.stringify(y.dims) + ' ' + ms.toFixed(1) + ' ms');
  }
}

main().catch(e => { console.error(String(e && e.stack || e)); process.exit(1); });
