# Camera topics on the robot, key = camera (spec Table 3), value = topic.
RealSenseCameraRGB: /camera/color/image_raw
RealSenseCameraRGBCompressed: /camera/color/image_raw/compressed
RealSenseCameraDepth: /camera/aligned_depth_to_color/image_raw
RealSenseCameraDepthCompressed: /camera/aligned_depth_to_color/image_raw/compressedDepth
RealSenseCameraInfo: /camera/color/camera_info
PepperFrontCamera: /naoqi_driver/camera/front/image_raw
PepperFrontCameraCompressed: /naoqi_driver/camera/front/image_raw/compressed
PepperDepthCamera: /naoqi_driver/camera/depth/image_raw
PepperFrontCameraInfo: /naoqi_driver/camera/front/camera_info
PepperDepthCameraInfo: /naoqi_driver/camera/depth/camera_info
