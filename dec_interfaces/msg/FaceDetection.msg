# Faces seen in one colour frame, published on /faceDetection/data by face_detection for
# every processed frame (empty arrays when no face is seen).
# The arrays are parallel: index i describes one face.

# stamp and frame_id of the colour image the faces were found on
# (frame_id is the colour camera's optical frame: x right, y down, z forward).
std_msgs/Header header

# face id as a decimal string: the associated person's track id when one matched,
# otherwise an id of the face node's own.
string[] face_label_id
# track id of the associated person from /personDetection/data, "" when none matched.
string[] person_label_id
# x, y: centre of the face box in colour-image pixels (origin top-left, x right, y down);
# z: depth of the face centre region in metres, 0.0 when no valid depth was found.
geometry_msgs/Point[] centroids
# face-box width in colour-image pixels.
float32[] width
# face-box height in colour-image pixels.
float32[] height
# face detector confidence, 0.0 to 1.0.
float32[] confidences
# head pose in degrees relative to looking straight into the camera, 0 = facing the robot
# (6DRepNet's convention, whichever model is used): yaw > 0 when the person turns to their
# right, pitch > 0 when they look up, roll > 0 when the head tilts clockwise in the image;
# composed as R = Rz(roll) Ry(yaw) Rx(pitch) (6DRepNet utils.get_R; x right, y up, z toward
# the camera), which matters on turned faces; NaN when the pose could not be estimated (e.g.
# a face too small).
float32[] yaw
float32[] pitch
float32[] roll
# true when |yaw|, |pitch| and |roll| are all within sixdrepnetHeadposeAngle (never for NaN).
bool[] mutual_gaze
# metric 3-D point of the face centre in metres, in the colour camera's optical frame
# (header.frame_id), from depth and the colour CameraInfo; x, y, z are NaN when unknown.
geometry_msgs/Point[] positions
