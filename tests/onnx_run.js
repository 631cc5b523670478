// Runs an ONNX policy with onnxruntime-node (an ONNX runtime no one here wrote) on the
// histories of a JSON file ([[H x 42 numbers] ...]) and prints the actions as JSON.
//   node onnx_run.js policy.onnx histories.json
const ort = require('onnxruntime-node');
const fs = require('fs');
(async () => {
  const session = await ort.InferenceSession.create(process.argv[2]);
  const out = [];
  for (const h of JSON.parse(fs.readFileSync(process.argv[3]))) {
    const r = await session.run({history: new ort.Tensor('float32', Float32Array.from(h.flat()), [1, h.length, h[0].length])});
    out.push(Array.from(r.actions.data));
  }
  console.log(JSON.stringify(out));
})();
