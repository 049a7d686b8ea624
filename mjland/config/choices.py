"""Every set of allowed choices, defined once: the config checks and the code that dispatches import these.

Pure: only the standard library (the numerics modules import it without pulling anything in).
"""

import re

#: The paper's schemes, then the baselines beside them (``mjland.control.baselines``).
PAPER_SCHEMES = ("etac", "ttac", "etc")
#: The baselines, each with its line for ``--help`` (docs/baselines.md).
BASELINE_SUMMARIES = {
    "pi": "fixed-gain constant-divergence PI (Paparazzi optical_flow_landing)",
    "adaptive_pi": "adaptive-gain divergence landing (Ho, de Croon et al., T-RO 2018)",
    "oracle_mpc": "ORACLE: ETAC's MPC on the true eq. (1) model from the sim",
}
BASELINE_SCHEMES = tuple(BASELINE_SUMMARIES)
SCHEMES = (*PAPER_SCHEMES, *BASELINE_SCHEMES)
SENSORS = ("vision", "synthetic")
PROFILES = ("sum_of_sines", "sine", "still")
#: The procedural deck textures (``mjland.sim.deck_texture``); ``TEXTURES`` adds a user's image file.
TEXTURE_FAMILIES = ("noise", "grid", "dots", "grain", "cellular")
TEXTURES = (*TEXTURE_FAMILIES, "file")
#: A landing-pad marking at the deck's centre (``mjland.sim.deck_marking``): none (the unmarked
#: deck), or nested ArUco markers.
MARKINGS = ("none", "aruco")
#: Correspondence methods of the image front end (``mjland.estimation.flow``; compared in docs/vision.md).
FLOW_METHODS = ("lk_keyframe", "lk_pair", "dis_keyframe", "ecc_keyframe")
#: How the vision estimator makes x from the log-height track (``mjland.estimation.vision``).
FLOW_ESTIMATORS = ("inertial", "image")
#: Where the vision estimator's deck normal comes from: world down by the attitude estimate (a
#: level deck), or the plane-induced homography of the images (``mjland.estimation.deck_normal``).
DECK_NORMALS = ("gravity", "homography")
#: The Koopman dictionaries' names (``mjland.koopman.observables``): the paper's and the affine one,
#: or ``poly<N>`` / ``poly<N>_affine`` up to degree ``MAX_DICTIONARY_DEGREE``.
MAX_DICTIONARY_DEGREE = 6
DICTIONARY_ALIASES = {"paper": "poly2", "affine": "poly2_affine"}
DICTIONARIES_TEXT = "'paper' (x, x^2), 'affine' (x, x^2, 1), 'poly<N>', 'poly<N>_affine' (N = 1..6)"
_DICTIONARY = re.compile(r"^poly([1-9][0-9]*)(_affine)?$")


def parse_dictionary(name) -> tuple[int, bool]:
    """(degree, has the constant 1) of a Koopman dictionary's name; ValueError naming the allowed ones."""
    if not isinstance(name, str):
        raise ValueError(f"observables: expected a name, got {name!r}; allowed: {DICTIONARIES_TEXT}")
    match = _DICTIONARY.match(DICTIONARY_ALIASES.get(name, name))
    if match is None or not 1 <= int(match.group(1)) <= MAX_DICTIONARY_DEGREE:
        raise ValueError(f"observables: unknown dictionary {name!r}; allowed: {DICTIONARIES_TEXT}")
    return int(match.group(1)), match.group(2) is not None


#: Which columns of the Koopman model the adaptation law corrects (``mjland.koopman.adaptation``).
STRUCTURES = ("input_affine", "full", "paper_law", "constant_trend", "constant_scaled")
#: Sea states of ``[sea] state``: 0 none (the [platform] heave), 2-6 the WMO code (``mjland.sim.at_sea.sea``).
SEA_STATE_CODES = (0, 2, 3, 4, 5, 6)
#: Dryden turbulence intensities of ``[wind] turbulence`` (``mjland.sim.at_sea.wind``, MIL-HDBK-1797).
TURBULENCE_LEVELS = ("off", "mean", "light", "moderate", "severe")
#: The MPC's input cost (``mjland.control.cost_shaping``): the paper's ``R u^2``, or scaled and steady.
INPUT_COSTS = ("paper", "steady_gain_scaled")
#: The touchdown's timing (``mjland.guidance.timing``): none (ETAC descends at once), or a hold above
#: the deck until it is predicted quiet over the descent.
TIMINGS = ("none", "quiescent")

__all__ = [
    "DICTIONARIES_TEXT",
    "DICTIONARY_ALIASES",
    "MAX_DICTIONARY_DEGREE",
    "parse_dictionary",
    "BASELINE_SCHEMES",
    "BASELINE_SUMMARIES",
    "DECK_NORMALS",
    "FLOW_ESTIMATORS",
    "FLOW_METHODS",
    "INPUT_COSTS",
    "MARKINGS",
    "PAPER_SCHEMES",
    "PROFILES",
    "SCHEMES",
    "SEA_STATE_CODES",
    "SENSORS",
    "STRUCTURES",
    "TEXTURES",
    "TEXTURE_FAMILIES",
    "TIMINGS",
    "TURBULENCE_LEVELS",
]
