# Audio topic on the robot, key = sensor, value = topic.
Microphone: /naoqi_driver/audio
