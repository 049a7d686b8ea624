"""Deck textures: seeded, deterministic, seamless procedural families, or a user's image; pure numpy.

Optic flow needs texture at every height (0.15 m to 10 m: a pixel covers 1 mm to
7 cm of deck), so each family has detail across scales, with different
statistics to test the estimator on (docs/vision.md):

- ``noise``: rank-equalised 1/f noise, 16 grey levels (the default; a plain
  checkerboard aliases: from altitude its period becomes a few pixels);
- ``grid``: painted deck markings, three nested periodic line grids on a worn
  surface (long straight edges, few corners: the aperture problem);
- ``dots``: sparse discs of every size (as many per view at every height) on a
  plain surface: most of the view flat, features isolated;
- ``grain``: a non-slip plate, low contrast: fine grain, a faint diamond tread and
  weak mottling (a fraction of the others' contrast);
- ``cellular``: flat cells with sharp edges at two scales (Worley/Voronoi), like
  tiles or cracked paint.

Every family is periodic on its tile (FFT construction or wrapped distances), so
``texrepeat`` shows no seams. ``python -m mjland.sim.deck_texture`` rewrites the
committed models/deck_texture.png (the ``noise`` family at its default seed).
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np

from mjland.config.choices import TEXTURE_FAMILIES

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


def _spectral_noise(rng: np.random.Generator, n: int, slope: float, f_lo: float = 0.0,
                    f_hi: float = 0.5) -> np.ndarray:
    """Zero-mean, unit-std periodic noise with power ~ f^-2 slope inside [f_lo, f_hi] cycles/texel."""
    fx = np.fft.fftfreq(n)[:, None]
    fy = np.fft.fftfreq(n)[None, :]
    f = np.sqrt(fx**2 + fy**2)
    f[0, 0] = 1.0
    amp = np.where((f >= f_lo) & (f <= f_hi), f**-slope, 0.0)
    amp[0, 0] = 0.0
    spec = (rng.normal(size=(n, n)) + 1j * rng.normal(size=(n, n))) * amp
    img = np.real(np.fft.ifft2(spec))
    return img / img.std()


def _grid(rng: np.random.Generator, n: int) -> np.ndarray:
    """Three nested line grids (paint on a worn, faintly mottled surface)."""
    img = 150.0 + 6.0 * _spectral_noise(rng, n, 1.0)
    pos = np.arange(n)
    cells = 1
    for level in range(3):
        cells *= int(rng.integers(3, 6))  # each grid divides the previous one's cells
        period = n / cells
        width = max(2.0, period * rng.uniform(0.06, 0.12))
        phase = rng.uniform(0, period)
        d = np.abs((pos - phase + period / 2) % period - period / 2)  # distance to a line
        line = np.clip(width / 2 + 0.5 - d, 0.0, 1.0)  # anti-aliased edge
        ink = rng.uniform(20.0, 60.0) if level != 1 else rng.uniform(200.0, 240.0)
        mask = np.maximum(line[:, None], line[None, :])
        img = img * (1 - mask) + ink * mask
    return img


def _dots(rng: np.random.Generator, n: int) -> np.ndarray:
    """Discs of radius 1 to 48 texels, as many per view at every height, covering ~25 %."""
    img = np.full((n, n), 200.0) + 2.0 * _spectral_noise(rng, n, 1.0)
    r_lo, r_hi = 1.0, 48.0
    # Radii with density ~ r^-3 (as many per view at every height), mean r^2 in closed form.
    mean_r2 = np.log(r_hi / r_lo) / (0.5 * (r_lo**-2 - r_hi**-2))
    n_dots = int(0.25 * n * n / (np.pi * mean_r2))
    u = rng.uniform(size=n_dots)
    radii = 1.0 / np.sqrt(1 / r_lo**2 - u * (1 / r_lo**2 - 1 / r_hi**2))
    centres = rng.uniform(0, n, size=(n_dots, 2))
    inks = rng.uniform(10.0, 90.0, size=n_dots)
    for (cy, cx), r, ink in zip(centres, radii, inks, strict=True):
        lo_y, hi_y = int(np.floor(cy - r - 1)), int(np.ceil(cy + r + 1))
        lo_x, hi_x = int(np.floor(cx - r - 1)), int(np.ceil(cx + r + 1))
        ys = np.arange(lo_y, hi_y + 1)
        xs = np.arange(lo_x, hi_x + 1)
        d = np.sqrt((ys[:, None] - cy) ** 2 + (xs[None, :] - cx) ** 2)
        cover = np.clip(r + 0.5 - d, 0.0, 1.0)
        yi, xi = ys % n, xs % n  # wrapped: the tile stays seamless
        patch = img[np.ix_(yi, xi)]
        img[np.ix_(yi, xi)] = patch * (1 - cover) + ink * cover
    return img


def _grain(rng: np.random.Generator, n: int) -> np.ndarray:
    """Non-slip plate: fine grain, a faint diamond tread, weak mottling; low contrast."""
    grain = _spectral_noise(rng, n, 0.0, f_lo=0.15)  # white above 0.15 cycles/texel
    mottle = _spectral_noise(rng, n, 1.0, f_hi=0.05)
    pitch = n / int(rng.integers(100, 140))  # ~3-4 cm diamonds
    y, x = np.mgrid[0:n, 0:n]
    u = ((x + y) / pitch) % 1.0 - 0.5
    v = ((x - y) / pitch) % 1.0 - 0.5
    tread = np.where(np.abs(u) + np.abs(v) < 0.3, 1.0, -0.4)
    return 120.0 + 6.0 * grain + 4.0 * tread + 8.0 * mottle


def _worley(rng: np.random.Generator, n: int, cells: int) -> tuple[np.ndarray, np.ndarray]:
    """Nearest-point cell index and F2 - F1 edge distance (texels) of one jittered point per cell."""
    c = n / cells
    jitter = rng.uniform(size=(cells, cells, 2))
    pts = np.empty((cells, cells, 2))
    pts[..., 0] = (np.arange(cells)[:, None] + jitter[..., 0]) * c
    pts[..., 1] = (np.arange(cells)[None, :] + jitter[..., 1]) * c
    coord = np.arange(n, dtype=np.float32)
    cell = (coord // c).astype(np.intp)
    best = np.full((n, n), np.inf, np.float32)
    second = np.full((n, n), np.inf, np.float32)
    label = np.zeros((n, n), np.intp)
    for dy in (-1, 0, 1):
        cy = (cell + dy) % cells
        for dx in (-1, 0, 1):
            cx = (cell + dx) % cells
            p = pts[cy[:, None], cx[None, :]]
            # Unwrapped across the tile edge: the neighbour's point as seen from this texel.
            py = (p[..., 0] + ((cell + dy - cy) * c)[:, None]).astype(np.float32)
            px = (p[..., 1] + ((cell + dx - cx) * c)[None, :]).astype(np.float32)
            d2 = (coord[:, None] - py) ** 2 + (coord[None, :] - px) ** 2
            closer = d2 < best
            np.minimum(second, np.where(closer, best, d2), out=second)
            np.copyto(best, d2, where=closer)
            np.copyto(label, cy[:, None] * cells + cx[None, :], where=closer)
    return label, np.sqrt(second) - np.sqrt(best)


def _cellular(rng: np.random.Generator, n: int) -> np.ndarray:
    """Flat-shaded cells with dark edges at two scales (~25 cm and ~3 cm at 3.9 mm per texel)."""
    big_n = int(rng.integers(12, 20))
    label, edge = _worley(rng, n, big_n)
    img = rng.uniform(70.0, 210.0, size=big_n * big_n)[label]
    img = np.where(edge < 3.0, 30.0, img)
    small_n = big_n * int(rng.integers(6, 9))
    label, edge = _worley(rng, n, small_n)
    img = img + rng.uniform(-35.0, 35.0, size=small_n * small_n)[label]
    return np.where(edge < 1.5, img * 0.55, img)


_MAKERS = {"grid": _grid, "dots": _dots, "grain": _grain, "cellular": _cellular}


@lru_cache(maxsize=8)
def _cached(family: str, seed: int, size_px: int) -> np.ndarray:
    if family == "noise":
        img = make_deck_texture(size_px, seed)
    else:
        img = np.clip(_MAKERS[family](np.random.default_rng(seed), size_px) + 0.5, 0, 255)
        img = img.astype(np.uint8)
    img.setflags(write=False)
    return img


def make_texture(family: str, seed: int = TEXTURE_SEED, size_px: int = TEXTURE_SIZE_PX) -> np.ndarray:
    """The ``family``'s size x size uint8 grey tile for ``seed`` (deterministic; read-only, cached)."""
    if family not in TEXTURE_FAMILIES:
        raise ValueError(f"texture family: got {family!r}; allowed: {', '.join(TEXTURE_FAMILIES)}")
    return _cached(family, int(seed), int(size_px))


def load_texture_file(path: str | Path) -> np.ndarray:
    """A user's image file (any format OpenCV reads) as an H x W x 3 uint8 RGB array."""
    import cv2

    from mjland.errors import InputError

    p = Path(path)
    img = cv2.imread(str(p), cv2.IMREAD_COLOR) if p.is_file() else None
    if img is None:
        why = "file not found" if not p.is_file() else "not an image OpenCV can read (PNG, JPEG, ...)"
        raise InputError(f"platform.texture_file: {p}: {why}")
    if min(img.shape[:2]) < 16:
        raise InputError(
            f"platform.texture_file: {p} is {img.shape[1]}x{img.shape[0]} px; need at least 16x16"
        )
    return cv2.cvtColor(img, cv2.COLOR_BGR2RGB)


def deck_texture_for(platform) -> np.ndarray | None:
    """The deck image a PlatformConfig asks for; None for the model's own file (noise, default seed)."""
    if platform.texture == "file":
        from mjland.config.files import resolve_path

        return load_texture_file(resolve_path(platform.texture_file))
    if platform.texture == "noise" and platform.texture_seed == TEXTURE_SEED:
        return None
    return make_texture(platform.texture, platform.texture_seed)


def pad_texture_for(platform) -> np.ndarray | None:
    """The landing pad's image a PlatformConfig asks for (``mjland.sim.deck_marking``); None when unmarked.

    The pad is drawn into the deck's own texture: the tile of its family and seed (a user's
    image as the deck shows it on a tile: grey, resampled to the tile's 1024 x 1024 texels).
    The pad covers the deck's central tile exactly (models/platform.xml: 5 x 5 tiles of 4 m,
    the central one from -2 to 2 m), so its texels are the deck's under it.
    """
    from mjland.sim.deck_marking import PAD_TEXEL_M, marking_layout, pad_texture

    layout = marking_layout(platform.marking)
    if layout is None:
        return None
    n = round(layout.side_m / PAD_TEXEL_M)
    if n != TEXTURE_SIZE_PX:
        raise ValueError(f"pad_texture_for: the pad must be one deck tile ({TEXTURE_SIZE_PX} px), not {n}")
    if platform.texture == "file":
        import cv2

        from mjland.config.files import resolve_path

        rgb = load_texture_file(resolve_path(platform.texture_file))
        tile = cv2.resize(cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY), (n, n), interpolation=cv2.INTER_AREA)
    else:
        tile = make_texture(platform.texture, platform.texture_seed, n)
    return pad_texture(layout, tile)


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
