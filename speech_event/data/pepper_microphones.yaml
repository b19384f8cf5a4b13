# Pepper's four head microphones: position in metres in the head frame (REP-103: x forward,
# y left, z up) and the naoqi_bridge_msgs/AudioBuffer channel id each one is published under.
# naoqi_driver interleaves them in the order of AudioBuffer.channel_map ([3, 5, 0, 2]).
frame_id: Head
microphones:
  FRONT_LEFT:  {channel: 0, position: [0.0313, 0.0343, 0.2066]}
  FRONT_RIGHT: {channel: 2, position: [0.0313, -0.0343, 0.2066]}
  REAR_LEFT:   {channel: 3, position: [-0.0267, 0.0343, 0.2066]}
  REAR_RIGHT:  {channel: 5, position: [-0.0267, -0.0343, 0.2066]}
