"""Rewrite an ONNX model's input dimensions (and its outputs') as symbolic or fixed, and
drop weights listed as graph inputs (an old exporter's habit that blocks ONNX Runtime's
constant folding: measured on CenterFace, 2.2x slower).

    python free_input_dims.py IN.onnx OUT.onnx DIM [DIM ...]

Each DIM is a number (fixed) or a name (symbolic). Runs in the model tools venv (needs onnx).
"""

import sys

import onnx


def main(source, target, *dims):
    model = onnx.load(source)
    weights = {initializer.name for initializer in model.graph.initializer}
    for graph_input in [i for i in model.graph.input if i.name in weights]:
        model.graph.input.remove(graph_input)
    graph_input = model.graph.input[0]
    for dimension, value in zip(graph_input.type.tensor_type.shape.dim, dims):
        if value.isdigit():
            dimension.dim_value = int(value)
        else:
            dimension.dim_param = value
    # outputs scale with the input: let shape inference work them out
    for output in model.graph.output:
        for dimension in output.type.tensor_type.shape.dim:
            dimension.dim_param = dimension.dim_param or 'dynamic'
    onnx.checker.check_model(model)
    onnx.save(model, target)


if __name__ == '__main__':
    main(*sys.argv[1:])
