# Tracked objects seen in one colour frame, published on /personDetection/data by
# person_detection for every processed frame (empty arrays when nothing is seen).
# The arrays are parallel: index i describes one tracked object.

# stamp and frame_id of the colour image the detections were made on
# (frame_id is the colour camera's optical frame: x right, y down, z forward).
std_msgs/Header header

# BYTETrack track id as a decimal string ("1", "2", ...); stable while the track lives.
string[] person_label_id
# COCO class name of the detection, e.g. "person".
string[] class_names
# COCO class index (0..79) of the detection in the model's class list.
int32[] class_ids
# detector confidence, 0.0 to 1.0.
float32[] confidences
# x, y: centre of the bounding box in colour-image pixels (origin top-left, x right, y down);
# z: depth of the centre region in metres, 0.0 when no valid depth was found.
geometry_msgs/Point[] centroids
# bounding-box width in colour-image pixels.
float32[] width
# bounding-box height in colour-image pixels.
float32[] height
# metric 3-D point of the box centre in metres, in the colour camera's optical frame
# (header.frame_id), back-projected from depth with the colour CameraInfo;
# x, y, z are NaN when depth or CameraInfo is unknown.
geometry_msgs/Point[] positions
