"""Deck-relative guidance for landing on a moving deck: pure numpy, one concept per module.

- ``deck_motion``: predicts the deck's heave, roll and pitch from its estimated history.
- ``quiescence``: the rule that says when the deck will be quiet enough to commit the final descent.
- ``position_hold``: tilt set-points that hold the vehicle over the pad centre, with a learned wind trim.
- ``relative_filter``: a Kalman filter of the vehicle relative to the pad and the deck's motion,
  from the IMU and the pad's pose in the images.
- ``lateral``: the filter and the position hold wired on a marked deck (the pad observations in, tilts out).
- ``timing``: a touchdown timed to the deck: hold above it, commit the descent when it is predicted quiet.

None of them reads the simulator or the configuration: inputs are arrays, floats and times.
docs/guidance.md documents them and the figures their tests measure.
"""
