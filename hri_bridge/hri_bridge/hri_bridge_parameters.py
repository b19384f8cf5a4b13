"""The ros4hri_bridge node's parameters, declared once.

config/hri_bridge_configuration.yaml mirrors this table.
"""

from dec_common.core.camera_parameters import CAMERA_PARAMETER
from dec_common.core.lifecycle_parameters import AUTOSTART_PARAMETER
from dec_common.core.parameter_spec import ParameterSpec

PARAMETERS = (
    CAMERA_PARAMETER,
    ParameterSpec('imageWidth', 640,
                  'Colour image width in pixels, used to normalise the regions of interest '
                  'until the camera\'s colour CameraInfo has been received (it then takes '
                  'precedence).',
                  minimum=1, maximum=10000),
    ParameterSpec('imageHeight', 480,
                  'Colour image height in pixels, as imageWidth.',
                  minimum=1, maximum=10000),
    ParameterSpec('lostIdGrace', 1.0,
                  'Seconds a face, body, person or voice id may be absent from the detections '
                  'before its per-id topics are destroyed; it leaves the /tracked list at once.',
                  minimum=0.0, maximum=60.0),
    ParameterSpec('speechLocale', 'en_US',
                  'Locale written in each LiveSpeech (/humans/voices/<id>/speech): the '
                  "language speech_recognition transcribes (ISO 639-1, '_', ISO 3166-1 "
                  "region); its 'language' field gets the same as an IETF tag (en-US)."),
    ParameterSpec('publishTf', True,
                  'Publish the face_<id> and gaze_<id> frames on /tf (tf2_msgs/TFMessage) '
                  'where tf2_msgs is installed; without it the frames are not published and a '
                  'warning says so.'),
    AUTOSTART_PARAMETER,
)
