"""Your reward terms. A term maps the world's batched StepView to a [B, N] tensor, one number
per environment and robot per step; the world multiplies it by its weight, adds it to each
robot's reward and logs it in the info as ``reward_<name>``.

Name a term in the configuration by its import path (config.yaml)::

    +env.reward_terms={smooth: 'my_terms:smooth_turning'}
    +env.reward={smooth: 0.05}

or pass the function itself: ``mingle.make_env(reward_terms={"smooth": smooth_turning},
reward={"smooth": 0.05})``. The fields of the view (positions, headings, speeds, LiDAR,
contacts, clearances, ...) are listed in mingle/world/metrics.py; the built-in terms in
mingle/world/rewards.py are more examples.
"""

from __future__ import annotations

from torch import Tensor

import mingle

MAX_TURN_RATE = mingle.ROBOTS["burger"].max_angular  # rad/s, the TurtleBot3 Burger's limit


def smooth_turning(view: mingle.StepView) -> Tensor:
    """``-(w / w_max)^2``, w = turn rate (rad/s): 0 driving straight, -1 turning flat out.

    Jerky steering wears a real robot's motors and blurs its LiDAR scans; this term asks
    for gentle turns. It is not potential-based, so it changes which behaviour is best:
    too large a weight and the robots stop turning at all.
    """
    return -(view.turn_rate / MAX_TURN_RATE).pow(2)
