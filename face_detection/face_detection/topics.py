"""The topics face_detection publishes (spec Table 6), named once for the node, the bag
tools and the tests."""

DATA = '/faceDetection/data'
DEBUG = '/faceDetection/debug'
