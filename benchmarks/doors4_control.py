"""The fair control for the shipped curriculum: a ``doors-4-original`` team trained on the hardest
stage directly, against the same team taken there through the curriculum, for the same frames.

The shipped ``curriculum-doors-6`` team is ``doors-4-original`` (the team shipped as ``doors-4``
before the learning signal was fixed, ``mingle/judging/teams.py``) continued through a curriculum (the first
three steps of its recipe in ``mingle/judging/teams.py``: ``cd6-a`` and ``cd6-b`` on
``curriculum=from_doors4_3obstacles``, ``cd6-c`` on ``curriculum=from_doors4``; 7.62M frames in
all) and then on the hardest stage. Chapter 7 once credited the curriculum with the difference
between the team before and after those 7.62M frames, which mixes the curriculum with the extra
training. This control spends the same frames without it. The arms, for one recipe seed:

* **curriculum**: the recipe's steps ``cd6-a`` to ``cd6-c`` (``teams.py train curriculum-doors-6
  --until cd6-c``, the same runs the recipe goes on from);
* **direct**: the same seed's ``doors-4-original`` team trained on the hardest stage from its first frame
  (``doors_clutter``, 6 robots, 2 obstacles, LiDAR noise 0.01 m, the recipe's batch of 120
  environments x 450 steps), for the curriculum arm's frames.

Both arms keep the recipe's earlier learning signal and step size (``ORIGINAL_SIGNAL`` and
``UNTUNED``) and start a new pooled critic (``train.init_critic=false``), so the only difference
is the worlds the frames were spent in. One seed per arm: this comparison costs about 3.5 hours
on 2 CPU cores per seed, so it has no seed-to-seed spread and states none; it says what one
replica of the shipped recipe did and nothing more. Each policy is judged on ``--episodes``
unseen episodes of the hardest stage (seeds from 10,000), sampled and by the mode. Writes
``mingle/results/doors4_control.json`` and ``benchmarks/results/doors4_control.png``::

    python benchmarks/doors4_control.py --seed 1 --threads 1             # train what is missing, judge
    python benchmarks/doors4_control.py --seed 1 --arms direct --no-judge  # train one arm only
    python benchmarks/doors4_control.py --seed 1 --judge-only              # judge the finished runs
"""

from mingle.judging.control import main

if __name__ == "__main__":
    main()
