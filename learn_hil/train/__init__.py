"""Training of the LEARN policy: stage 1 DAgger imitation of the SBC expert, stage 2 PPO.

`learn_hil.train.trainer.train(config, out_dir)` runs the pipeline; `learn-hil train CONFIG` is its CLI.
Heavy imports (torch) happen inside the functions.
"""

from learn_hil.train.config import TrainConfig, TrainConfigError, config_from_dict, load_config

__all__ = ["TrainConfig", "TrainConfigError", "config_from_dict", "load_config"]
