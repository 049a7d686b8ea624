"""The camera images a recording keeps: how many per second, and their JPEG encoding."""

from __future__ import annotations

import math

import numpy as np

#: The most camera images per second a landing's recording keeps: it bounds the recording's size.
RECORDED_IMAGE_HZ = 50.0


def image_every_for(frame_hz: float) -> int:
    """Keep every n-th camera frame so that at most ``RECORDED_IMAGE_HZ`` images per second are recorded."""
    return max(1, math.ceil(frame_hz / RECORDED_IMAGE_HZ - 1e-9))


class JpegEncoder:
    """A camera frame (H x W gray or H x W x 3 RGB, uint8) to JPEG bytes at ``quality``."""

    def __init__(self, quality: int = 80):
        if not isinstance(quality, int) or not 1 <= quality <= 100:
            raise ValueError(f"record.jpeg_quality: must be an integer in 1..100, got {quality!r}")
        import cv2  # here, so that importing the recording package costs no OpenCV

        self._cv2 = cv2
        self._params = [cv2.IMWRITE_JPEG_QUALITY, quality]

    def encode(self, frame: np.ndarray) -> bytes:
        """The frame's JPEG bytes; ValueError naming ``StepRecord.frame`` if it is not an image."""
        img = np.asarray(frame)
        if img.dtype != np.uint8:
            raise ValueError(f"StepRecord.frame: expected uint8 pixels, got {img.dtype}")
        if img.ndim == 3 and img.shape[2] == 3:
            img = img[:, :, ::-1]  # RGB in, OpenCV encodes BGR
        elif img.ndim != 2:
            raise ValueError(f"StepRecord.frame: expected HxW or HxWx3, got shape {img.shape}")
        ok, buf = self._cv2.imencode(".jpg", img, self._params)
        if not ok:
            raise RuntimeError("JPEG encoding of the camera frame failed")
        return buf.tobytes()
