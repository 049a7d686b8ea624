"""Generate the deck texture: seamless multi-scale (1/f) noise, so optic flow has texture at every height.

A plain checkerboard aliases in a downward camera (its period becomes a few
pixels from altitude and flow locks onto the wrong period). 1/f noise has
features at every scale; rank equalisation gives full contrast; the FFT
construction makes the tile seamless for ``texrepeat``. Regenerate with
``python -m mjland.sim.deck_texture`` (deterministic: fixed seed).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

TEXTURE_SIZE_PX = 1024
TEXTURE_SEED = 20240601
GREY_LEVELS = 16


def make_deck_texture(size_px: int = TEXTURE_SIZE_PX, seed: int = TEXTURE_SEED) -> np.ndarray:
    """A size x size uint8 image of seamless, rank-equalised 1/f noise in 16 grey levels."""
    rng = np.random.default_rng(seed)
    fx = np.fft.fftfreq(size_px)[:, None]
    fy = np.fft.fftfreq(size_px)[None, :]
    f = np.sqrt(fx**2 + fy**2)
    f[0, 0] = 1.0
    spec = (rng.normal(size=(size_px, size_px)) + 1j * rng.normal(size=(size_px, size_px))) / f
    spec[0, 0] = 0.0
    img = np.real(np.fft.ifft2(spec))
    rank = img.ravel().argsort().argsort().reshape(size_px, size_px)
    img8 = (rank / (size_px * size_px - 1) * 255).astype(np.uint8)
    step = 256 // GREY_LEVELS
    return ((img8 // step) * (255 // (GREY_LEVELS - 1))).astype(np.uint8)


def write_deck_texture(path: str | Path) -> Path:
    """Write the texture PNG (the committed models/deck_texture.png came from this)."""
    import cv2

    p = Path(path)
    if not cv2.imwrite(str(p), make_deck_texture(), [cv2.IMWRITE_PNG_COMPRESSION, 9]):
        raise OSError(f"could not write the deck texture to {p}")
    return p


if __name__ == "__main__":
    from mjland.paths import MODELS_DIR

    print(write_deck_texture(MODELS_DIR / "deck_texture.png"))
