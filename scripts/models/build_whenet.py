"""Build WHENet (Zhou and Gregson, BMVC 2020) from its Keras weights and convert it to ONNX
with tf2onnx, the graph holding the whole model: RGB crops in, yaw, pitch, roll in degrees
out.

    tools-venv/bin/python build_whenet.py WHENet.h5 OUTPUT.onnx OPSET

The network is the upstream one (EfficientNet-B0 without its top, global average pooling,
one dense layer of bins per angle: 120 of 3 deg for yaw over the full circle, 66 of 3 deg
for pitch and roll from -99 deg); the graph adds the upstream pre-processing (0..1, ImageNet
mean and deviation) and read-out (softmax, expected bin, degrees), so that the node feeds
float RGB crops of 224 x 224 in 0..255 and reads angles. Runs in the model tools venv
(tensorflow, tf2onnx, efficientnet, keras-applications). Converted from the Keras model in
this process: a SavedModel in between took four times as long.
"""

import sys

import tensorflow as tf
from efficientnet import model as efficientnet_model

CROP_SIZE = 224
_MEAN = (0.485, 0.456, 0.406)
_STD = (0.229, 0.224, 0.225)
# (layer name in WHENet.h5, bins, degrees of bin 0); every bin is 3 degrees wide
_HEADS = (('yaw_new', 120, -180.0), ('pitch_new', 66, -99.0), ('roll_new', 66, -99.0))
_BIN_DEG = 3.0


def whenet(weights: str) -> tf.keras.Model:
    keras = tf.keras
    base = efficientnet_model.EfficientNetB0(
        include_top=False, weights=None, input_shape=(CROP_SIZE, CROP_SIZE, 3),
        backend=keras.backend, layers=keras.layers, models=keras.models, utils=keras.utils)
    pooled = keras.layers.GlobalAveragePooling2D()(base.output)
    heads = [keras.layers.Dense(name=name, units=bins)(pooled) for name, bins, _ in _HEADS]
    network = keras.models.Model(inputs=base.input, outputs=heads)
    network.load_weights(weights)

    crops = keras.Input((CROP_SIZE, CROP_SIZE, 3), name='crops')
    normalised = (crops / 255.0 - tf.constant(_MEAN)) / tf.constant(_STD)
    angles = []
    for logits, (_, bins, first_deg) in zip(network(normalised), _HEADS):
        expected_bin = tf.reduce_sum(tf.nn.softmax(logits) * tf.range(bins, dtype=tf.float32),
                                     axis=1)
        angles.append(expected_bin * _BIN_DEG + first_deg)
    stacked = keras.layers.Lambda(lambda columns: tf.stack(columns, axis=1),
                                  name='yaw_pitch_roll')(angles)
    return keras.Model(crops, stacked)


def main() -> None:
    import tf2onnx
    weights, output, opset = sys.argv[1:4]
    tf2onnx.convert.from_keras(
        whenet(weights), opset=int(opset), output_path=output,
        input_signature=(tf.TensorSpec([None, CROP_SIZE, CROP_SIZE, 3], tf.float32,
                                       name='crops'),))


if __name__ == '__main__':
    main()
