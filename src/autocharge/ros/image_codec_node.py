"""image_compressor and image_decompressor nodes: the two directions of image_transport's
``compressed`` transport (autocharge.perception.codec), which Debian does not package.

image_compressor    subscribes ``in`` (sensor_msgs/Image), publishes ``out``
                    (sensor_msgs/CompressedImage), e.g. camera/image_raw ->
                    camera/image_raw/compressed for recording.
image_decompressor  subscribes ``in`` (sensor_msgs/CompressedImage), publishes ``out``
                    (sensor_msgs/Image), e.g. on replay, for rviz: the role of
                    ``rosrun image_transport republish compressed in:=... raw out:=...``.
Header (stamp, frame_id) is kept. An image that cannot be converted is dropped with a
throttled warning.
"""
import rospy
from sensor_msgs.msg import CompressedImage, Image

from autocharge.perception.codec import ImageCodecConfig, ImageCodecError, compress, decompress
from autocharge.ros import params
from autocharge.ros.conversions import image_to_numpy, numpy_to_image
from autocharge.ros.publishers import Publisher



class ImageCompressorNode:
    def __init__(self):
        self.cfg = params.load(ImageCodecConfig)
        self.pub = Publisher("out", CompressedImage, queue_size=5)
        self.sub = rospy.Subscriber("in", Image, self.on_image, queue_size=5, buff_size=2 ** 24)
        rospy.loginfo("%s: %s -> %s (%s)", rospy.get_name(), self.sub.resolved_name,
                      self.pub.resolved_name, self.cfg.format)

    def on_image(self, msg):
        try:
            fmt, data = compress(image_to_numpy(msg), msg.encoding, self.cfg)
        except ValueError as e:  # ImageCodecError, or a malformed Image
            rospy.logwarn_throttle(params.WARN_PERIOD, "%s: image dropped: %s" % (rospy.get_name(), e))
            return
        self.pub.publish(CompressedImage(header=msg.header, format=fmt, data=data))


class ImageDecompressorNode:
    def __init__(self):
        self.pub = Publisher("out", Image, queue_size=5)
        self.sub = rospy.Subscriber("in", CompressedImage, self.on_image, queue_size=5,
                                    buff_size=2 ** 22)
        rospy.loginfo("%s: %s -> %s", rospy.get_name(), self.sub.resolved_name,
                      self.pub.resolved_name)

    def on_image(self, msg):
        try:
            img, encoding = decompress(msg.format, msg.data)
        except ImageCodecError as e:
            rospy.logwarn_throttle(params.WARN_PERIOD, "%s: image dropped: %s" % (rospy.get_name(), e))
            return
        out = numpy_to_image(img, encoding, frame_id=msg.header.frame_id)
        out.header = msg.header
        self.pub.publish(out)
