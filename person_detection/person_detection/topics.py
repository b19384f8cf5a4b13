"""The topics person_detection publishes (spec Table 3), named once for the node, the
face node, the bag tools and the tests."""

DATA = '/personDetection/data'
DEBUG = '/personDetection/debug'
DEPTH_DEBUG = '/personDetection/depth_debug'
