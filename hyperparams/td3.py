"""RL Baselines3 Zoo hyperparameters: TD3 + HER on the microbot_rl env ids, as ``microbot-train
algo=td3_her`` trains (made from conf/ by :func:`microbot_rl.nav.zoo.zoo_hyperparams`)::

    python -m rl_zoo3.train --algo td3 --env microbot_rl/VesselNav-v0 \\
        --gym-packages microbot_rl -conf hyperparams/td3.py --env-kwargs noise:False

``--env-kwargs noise:False``: the authors' noise-free training world, as ``microbot-train``
(the env ids default to Brownian noise on, the physics every evaluation uses).
The features extractor, by its import path: microbot_rl.nav.features.VoxelTargetExtractor.
"""

from microbot_rl.nav.features import VoxelTargetExtractor
from microbot_rl.nav.zoo import zoo_hyperparams

hyperparams = zoo_hyperparams("td3")
for _params in hyperparams.values():
    assert _params["policy_kwargs"]["features_extractor_class"] is VoxelTargetExtractor
