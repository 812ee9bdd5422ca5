panoair_module(NAME io DEPS core camera imu LIBS opencv_core opencv_imgcodecs opencv_imgproc deflate)
