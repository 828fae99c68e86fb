// Makes tests/identify/data/face_api_reference.json from face-api itself.
// Usage (one-off, by hand; not part of the build):
//   tar -xzf models/cache/vladmandic-face-api-1.7.15.tgz package/dist/face-api.esm.js
//   # face-api's ESM bundle expects a browser or tfjs-node; under plain node
//   # two shims are needed in the extracted copy: `new this.util.TextEncoder`
//   # -> `new TextEncoder` (and TextDecoder likewise), and its isTypedArray
//   # to test `instanceof Float32Array/Int32Array/Uint8Array/Uint8ClampedArray`.
//   node make_face_api_reference.mjs models/cache/face-api > face_api_reference.json
// (the import path below is that of the extracted package/dist folder)
// Reference outputs of face-api's own networks (tfjs cpu backend) on a
// deterministic input pattern, for hamon's layer-exact C++ tests.
import * as faceapi from './package/dist/face-api.esm.js';
import fs from 'fs';
const tf = faceapi.tf;
await tf.setBackend('cpu'); await tf.ready();
const dir = process.argv[2];
function load(name) {
  const manifest = JSON.parse(fs.readFileSync(`${dir}/${name}-weights_manifest.json`));
  const buf = fs.readFileSync(`${dir}/${name}.bin`);
  const ab = buf.buffer.slice(buf.byteOffset, buf.byteOffset + buf.byteLength);
  return tf.io.decodeWeights(ab, manifest[0].weights);
}
function pattern(n) {
  const a = new Float32Array(n * n * 3);
  for (let y = 0; y < n; ++y) for (let x = 0; x < n; ++x) for (let c = 0; c < 3; ++c)
    a[(y * n + x) * 3 + c] = (x * 7 + y * 13 + c * 50 + ((x * y) % 31)) % 256;
  return tf.tensor4d(a, [1, n, n, 3]);
}
const rec = faceapi.nets.faceRecognitionNet; rec.loadFromWeightMap(load('face_recognition_model'));
const emb = Array.from(await rec.forwardInput(await faceapi.toNetInput(pattern(150))).data());
const lm = faceapi.nets.faceLandmark68Net; lm.loadFromWeightMap(load('face_landmark_68_model'));
const raw = Array.from(await lm.runNet(await faceapi.toNetInput(pattern(112))).data());
console.log(JSON.stringify({pattern: "(x*7 + y*13 + c*50 + (x*y)%31) % 256, RGB, row-major", embedding_150: emb, landmarks_raw_112: raw}));
