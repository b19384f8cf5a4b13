"""Complete a TF.js graph's node attributes that tf2onnx 1.16 needs but the TF.js converter
left out, and write the graph beside the original (its weight files are found by name).

    python complete_tfjs_attrs.py IN/model.json OUT/model.json

- `_FusedConv2D` / `FusedDepthwiseConv2dNative` without `TArgs` (the types of the fused
  extra inputs): float for each of its `num_args`;
- any type attribute left at its TensorFlow default (e.g. TopKV2's `index_type`): the default
  written out, since tf2onnx reads output types from the attributes only.
Runs in the model tools venv (needs tensorflow).
"""

import json
import sys

from tensorflow.core.framework import types_pb2
from tensorflow.python.framework import op_def_registry

FUSED = ('_FusedConv2D', 'FusedDepthwiseConv2dNative')


def complete(node):
    attrs = node.setdefault('attr', {})
    if node['op'] in FUSED and 'TArgs' not in attrs:
        attrs['TArgs'] = {'list': {'type': ['DT_FLOAT'] * int(attrs['num_args']['i'])}}
    op_def = op_def_registry.get(node['op'])
    for attr in op_def.attr if op_def else ():
        if attr.name not in attrs and attr.type == 'type' and attr.HasField('default_value'):
            attrs[attr.name] = {'type': types_pb2.DataType.Name(attr.default_value.type)}


def main(source, target):
    with open(source) as stream:
        model = json.load(stream)
    for node in model['modelTopology']['node']:
        complete(node)
    for function in model['modelTopology'].get('library', {}).get('function', []):
        for node in function.get('nodeDef', []):
            complete(node)
    with open(target, 'w') as stream:
        json.dump(model, stream)


if __name__ == '__main__':
    main(*sys.argv[1:])
