#!/usr/bin/env python3
"""Writes the ONNX file of a student policy from the graph `ftquad export --format onnx`
describes (src/ftquad/deploy/control/policy_graph.h: its operations, the exported module's
parameters and deployment data), with Debian's python3-onnx, and checks it.

  export_onnx.py GRAPH.json OUT.onnx
"""
import json
import sys

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper


def build(graph):
    nodes, inits = [], []
    count = [0]

    def fresh(base):
        count[0] += 1
        return f"{base}_{count[0]}"

    def const(name, values, dtype=np.int64):
        inits.append(numpy_helper.from_array(np.array(values, dtype=dtype), name))
        return name

    params = {}
    for name, p in graph["params"].items():
        params[name] = np.array(p["data"], dtype=np.float32).reshape(p["shape"])
    current = {"history": "history"}  # graph value name -> ONNX tensor holding its newest value

    for op in graph["ops"]:
        kind, ins = op["kind"], [current[i] for i in op["in"]]
        out = fresh(op["out"])
        x = ins[0]
        if kind == "normalize":
            inits.append(numpy_helper.from_array(params["obs_mean"], "obs_mean"))
            inits.append(numpy_helper.from_array((np.sqrt(params["obs_var"]) + np.float32(0.01)).astype(np.float32), "obs_scale"))
            centred = fresh("centred")
            nodes += [helper.make_node("Sub", [x, "obs_mean"], [centred]), helper.make_node("Div", [centred, "obs_scale"], [out])]
        elif kind == "linear":
            w, b = op["param"] + "_weight", op["param"] + "_bias"
            inits.append(numpy_helper.from_array(np.ascontiguousarray(params[w].T), w + "_t"))
            inits.append(numpy_helper.from_array(params[b], b))
            product = fresh("product")
            nodes += [helper.make_node("MatMul", [x, w + "_t"], [product]), helper.make_node("Add", [product, b], [out])]
        elif kind == "elu":
            nodes.append(helper.make_node("Elu", [x], [out], alpha=1.0))
        elif kind == "conv":  # ONNX's Conv is channels first: [B, T, C] -> [B, C, T] and back
            w, b = op["param"] + "_weight", op["param"] + "_bias"
            weight = params[w]
            inits.append(numpy_helper.from_array(np.ascontiguousarray(weight.reshape(weight.shape[0], -1, op["kernel"])), w + "_kernel"))
            inits.append(numpy_helper.from_array(params[b], b))
            channels_first, convolved = fresh("channels_first"), fresh("convolved")
            nodes += [helper.make_node("Transpose", [x], [channels_first], perm=[0, 2, 1]),
                      helper.make_node("Conv", [channels_first, w + "_kernel", b], [convolved], kernel_shape=[op["kernel"]],
                                       strides=[op["stride"]], dilations=[op["dilation"]]),
                      helper.make_node("Transpose", [convolved], [out], perm=[0, 2, 1])]
        elif kind == "causal_pad":
            nodes.append(helper.make_node("Pad", [x, const(fresh("pads"), [0, op["pad"], 0, 0, 0, 0])], [out], mode="constant"))
        elif kind == "add":
            nodes.append(helper.make_node("Add", [x, ins[1]], [out]))
        elif kind == "flatten":
            nodes.append(helper.make_node("Flatten", [x], [out], axis=1))
        elif kind == "last_step":
            nodes.append(helper.make_node("Gather", [x, const(fresh("newest"), -1)], [out], axis=1))
        elif kind == "concat":
            nodes.append(helper.make_node("Concat", [x, ins[1]], [out], axis=-1))
        else:
            raise ValueError(f"unknown operation '{kind}' in the graph")
        current[op["out"]] = out
    nodes.append(helper.make_node("Identity", [current["actions"]], ["actions"]))
    h, d = graph["history"], graph["obs_dim"]
    g = helper.make_graph(nodes, "ftquad_policy",
                          [helper.make_tensor_value_info("history", TensorProto.FLOAT, ["batch", h, d])],
                          [helper.make_tensor_value_info("actions", TensorProto.FLOAT, ["batch", graph["metadata"]["action_dim"]])],
                          inits)
    model = helper.make_model(g, producer_name="ftquad", opset_imports=[helper.make_opsetid("", 13)])
    model.ir_version = 8
    for key, value in graph["metadata"].items():
        entry = model.metadata_props.add()
        entry.key, entry.value = key, value if isinstance(value, str) else json.dumps(value)
    onnx.checker.check_model(model)
    return model


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    with open(sys.argv[1]) as f:
        graph = json.load(f)
    onnx.save(build(graph), sys.argv[2])


if __name__ == "__main__":
    main()
