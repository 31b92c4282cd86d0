"""autocharge.perception.codec: image_transport's compressed format, both directions (no roscore)."""
import cv2
import numpy as np
import pytest

from autocharge.config import ConfigError
from autocharge.perception.codec import ImageCodecConfig, ImageCodecError, compress, decompress

JPEG_MAGIC = b"\xff\xd8\xff"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
JPEG_MEAN_ERROR = 2.0   # [0..255] mean absolute error of a smooth image at quality 80
RED = (255, 0, 0)       # rgb8


def gradient(channels=3, h=48, w=64):
    """A smooth test image (JPEG keeps it well), a different ramp per channel."""
    y, x = np.mgrid[0:h, 0:w]
    ramps = [x * 255 // (w - 1), y * 255 // (h - 1), (x + y) * 255 // (w + h - 2)]
    img = np.stack(ramps[:channels], axis=2).astype(np.uint8)
    return img[:, :, 0] if channels == 1 else img


@pytest.mark.parametrize("encoding,fmt", [
    ("rgb8", "rgb8; jpeg compressed bgr8"),  # compressed_image_transport's strings
    ("bgr8", "bgr8; jpeg compressed bgr8"),
    ("mono8", "mono8; jpeg compressed "),
])
def test_format_strings_are_image_transports(encoding, fmt):
    img = gradient(1 if encoding == "mono8" else 3)
    f, data = compress(img, encoding)
    assert f == fmt
    assert data.startswith(JPEG_MAGIC)
    f, data = compress(img, encoding, ImageCodecConfig(format="png"))
    assert f == fmt.replace("jpeg", "png")
    assert data.startswith(PNG_MAGIC)


def test_the_file_holds_bgr_as_image_transport_decodes_it():
    img = np.zeros((16, 16, 3), np.uint8)
    img[:] = RED
    _, data = compress(img, "rgb8", ImageCodecConfig(format="png"))
    raw = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED)
    assert raw[0, 0].tolist() == [0, 0, 255]  # B, G, R


@pytest.mark.parametrize("encoding", ["rgb8", "bgr8", "mono8"])
def test_png_round_trip_is_exact(encoding):
    img = gradient(1 if encoding == "mono8" else 3)
    out, enc = decompress(*compress(img, encoding, ImageCodecConfig(format="png")))
    assert enc == encoding
    assert out.dtype == np.uint8 and np.array_equal(out, img)


@pytest.mark.parametrize("encoding", ["rgb8", "mono8"])
def test_jpeg_round_trip_keeps_the_picture_and_its_channel_order(encoding):
    img = gradient(1 if encoding == "mono8" else 3)
    out, enc = decompress(*compress(img, encoding))
    assert enc == encoding and out.shape == img.shape
    assert np.abs(out.astype(int) - img).mean() <= JPEG_MEAN_ERROR


def test_bare_format_of_older_publishers_decodes_as_the_file_holds():
    _, data = compress(gradient(), "bgr8")
    out, enc = decompress("jpeg", data)
    assert enc == "bgr8" and out.shape == (48, 64, 3)
    _, data = compress(gradient(1), "mono8")
    assert decompress("jpeg", data)[1] == "mono8"


def test_bad_input_is_a_clear_error():
    with pytest.raises(ImageCodecError, match="rgba8"):
        compress(np.zeros((4, 4, 4), np.uint8), "rgba8")
    with pytest.raises(ImageCodecError, match="does not fit"):
        compress(np.zeros((4, 4), np.uint8), "rgb8")
    with pytest.raises(ImageCodecError, match="does not fit"):
        compress(np.zeros((4, 4, 3), np.float32), "rgb8")
    with pytest.raises(ImageCodecError, match="decode"):
        decompress("rgb8; jpeg compressed bgr8", b"not a jpeg")
    with pytest.raises(ImageCodecError, match="16UC1"):
        decompress("16UC1; png compressed ", b"")


@pytest.mark.parametrize("field,value", [("format", "tiff"), ("jpeg_quality", 0),
                                         ("jpeg_quality", 101), ("png_level", 10)])
def test_bad_parameters_are_refused(field, value):
    with pytest.raises(ConfigError, match=field):
        ImageCodecConfig(**{field: value})
