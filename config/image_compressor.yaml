# image_compressor node: camera/image_raw -> camera/image_raw/compressed, as image_transport's
# compressed plugin writes it (format string "rgb8; jpeg compressed bgr8", the JPEG bytes).

# "jpeg" (lossy: about 10 kB a 640x480 simulated frame at quality 80, 0.1 MB per sim second
# against 9.2 MB raw) or "png" (lossless, larger). Default jpeg.
format: jpeg
# [1..100] JPEG quality. Default 80 (image_transport's).
jpeg_quality: 80
# [0..9] PNG compression level (format png only). Default 9 (image_transport's).
png_level: 9
