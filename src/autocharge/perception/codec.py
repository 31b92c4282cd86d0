"""Compressed camera images as image_transport's ``compressed`` plugin writes them (no ROS here).

Debian ships image_transport but not its compressed plugin, so the package carries the two
directions itself: ``compress`` for recording (``camera/image_raw/compressed``, a
sensor_msgs/CompressedImage) and ``decompress`` for replay (the role of ``image_transport
republish compressed raw``). The wire format is the plugin's:

  format  "<raw encoding>; jpeg compressed bgr8" for colour images (the data is a BGR JPEG),
          "<raw encoding>; jpeg compressed " for mono8; ``png`` in place of ``jpeg`` likewise
  data    the file bytes cv2.imencode writes (".jpg" / ".png")

so a bag recorded here plays into any ROS image_transport subscriber, and one recorded by the
plugin decodes here.
"""
import dataclasses

import cv2
import numpy as np

from autocharge.config import ConfigError, check

FORMATS = ("jpeg", "png")
# raw encodings handled -> cv2 conversion to the plugin's BGR target (None: stored as is)
_TO_BGR = {"rgb8": cv2.COLOR_RGB2BGR, "bgr8": None, "mono8": None}


class ImageCodecError(ValueError):
    """An image or a compressed message that cannot be converted."""


@dataclasses.dataclass
class ImageCodecConfig:
    format: str = "jpeg"    # "jpeg" or "png" (image_transport's compressed/format)
    jpeg_quality: int = 80  # [1..100] JPEG quality (image_transport's default 80)
    png_level: int = 9      # [0..9] PNG compression level (image_transport's default 9)

    def __post_init__(self):
        if self.format not in FORMATS:
            raise ConfigError("parameter format=%r must be one of %s"
                              % (self.format, ", ".join(FORMATS)))
        self.jpeg_quality = int(check("jpeg_quality", self.jpeg_quality, 1, 100))
        self.png_level = int(check("png_level", self.png_level, 0, 9))


def compress(img, encoding, cfg=ImageCodecConfig()):
    """(format string, bytes) of image ``img`` ((H, W) or (H, W, 3) uint8) in raw ``encoding``
    (rgb8, bgr8 or mono8), compressed as ``cfg`` says. Raises ImageCodecError."""
    if encoding not in _TO_BGR:
        raise ImageCodecError("image encoding %r cannot be compressed (use one of %s)"
                              % (encoding, ", ".join(sorted(_TO_BGR))))
    img = np.asarray(img)
    channels = 1 if encoding == "mono8" else 3
    if img.dtype != np.uint8 or img.shape[2:] != ((channels,) if channels == 3 else ()):
        raise ImageCodecError("array %s %s does not fit encoding %s"
                              % (img.shape, img.dtype, encoding))
    fmt = "%s; %s compressed %s" % (encoding, cfg.format, "bgr8" if channels == 3 else "")
    if _TO_BGR[encoding] is not None:
        img = cv2.cvtColor(img, _TO_BGR[encoding])
    if cfg.format == "jpeg":
        ok, buf = cv2.imencode(".jpg", img, [cv2.IMWRITE_JPEG_QUALITY, cfg.jpeg_quality])
    else:
        ok, buf = cv2.imencode(".png", img, [cv2.IMWRITE_PNG_COMPRESSION, cfg.png_level])
    if not ok:
        raise ImageCodecError("cv2.imencode (%s) failed on a %s image" % (cfg.format, img.shape))
    return fmt, buf.tobytes()


def decompress(fmt, data):
    """(image, raw encoding) of a CompressedImage's ``format`` string and ``data`` bytes: the
    raw encoding the format names (rgb8, bgr8 or mono8; a bare "jpeg"/"png" format, as older
    publishers write, gives bgr8 or mono8 as the file holds). Raises ImageCodecError."""
    encoding = fmt.split(";")[0].strip() if ";" in fmt else ""
    if encoding and encoding not in _TO_BGR:
        raise ImageCodecError("compressed image of raw encoding %r not handled (one of %s)"
                              % (encoding, ", ".join(sorted(_TO_BGR))))
    img = cv2.imdecode(np.frombuffer(data, dtype=np.uint8), cv2.IMREAD_UNCHANGED)
    if img is None or img.dtype != np.uint8 or img.ndim == 3 and img.shape[2] != 3:
        raise ImageCodecError("compressed image (%r, %d bytes) does not decode to 8-bit mono "
                              "or colour" % (fmt, len(data)))
    if not encoding:
        encoding = "mono8" if img.ndim == 2 else "bgr8"
    want_color = encoding != "mono8"
    if want_color and img.ndim == 2:
        img = cv2.cvtColor(img, cv2.COLOR_GRAY2BGR)
    elif not want_color and img.ndim == 3:
        img = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)
    if encoding == "rgb8":
        img = cv2.cvtColor(img, cv2.COLOR_BGR2RGB)
    return img, encoding
