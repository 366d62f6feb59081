"""Features extractor: 3D convolutions over the voxel cube, a dense branch over ``p`` and the
target in the robot frame."""

from __future__ import annotations

import gymnasium as gym
import torch
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

#: Conv trunks by ``policy.arch`` (:func:`conv_trunk`).
ARCHS = ("cpu", "paper")

#: Robot-frame target is clipped to the sensor's reach (a), then scaled (authors' code).
TARGET_CLIP = 27.5
TARGET_SCALE = 20.0


def steering_frame_torch(p: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """``q1 = e_z x p / |.|`` (``e_x x p`` at the pole) and ``q2 = p x q1``, batched.

    The same convention as :func:`microbot_rl.world.robot.steering_frame`.
    """
    px, py, pz = p.unbind(-1)
    zero = torch.zeros_like(px)
    a = torch.stack([-py, px, zero], -1)
    b = torch.stack([zero, -pz, py], -1)
    na = a.norm(dim=-1, keepdim=True)
    q1 = torch.where(na > 1e-9, a / na.clamp_min(1e-12), b / b.norm(dim=-1, keepdim=True).clamp_min(1e-12))
    return q1, torch.linalg.cross(p, q1)


def robot_frame_target(achieved: torch.Tensor, desired: torch.Tensor, p: torch.Tensor) -> torch.Tensor:
    """Target relative to the robot in its frame ``(p, q1, q2)``, clipped and scaled."""
    p = p / p.norm(dim=-1, keepdim=True).clamp_min(1e-12)
    q1, q2 = steering_frame_torch(p)
    rel = desired - achieved
    local = torch.stack([(rel * p).sum(-1), (rel * q1).sum(-1), (rel * q2).sum(-1)], -1)
    return local.clamp(-TARGET_CLIP, TARGET_CLIP) / TARGET_SCALE


#: Byte -> its 8 bits (little bit order), as floats: one gather unpacks a batch.
_BIT_TABLE = ((torch.arange(256).unsqueeze(1) >> torch.arange(8)) & 1).to(torch.float32)


def unpack_bits(packed: torch.Tensor, size: int) -> torch.Tensor:
    """``(B, ceil(n^3/8))`` packed bytes (as float or uint8) -> ``(B, 1, n, n, n)`` float 0/1."""
    bits = _BIT_TABLE.to(packed.device)[packed.to(torch.int64)]
    return bits.flatten(1)[:, : size**3].reshape(-1, 1, size, size, size)


def conv_trunk(arch: str, size: int) -> nn.Sequential:
    """``paper``: the authors' two Conv3d(k2, p1)+BN+ReLU+MaxPool2 layers (32, 64 channels);
    ``cpu``: two strided Conv3d(k3) layers (8, 16 channels), ~50x fewer multiply-adds."""
    if arch == "paper":
        return nn.Sequential(
            nn.Conv3d(1, 32, 2, padding=1),
            nn.BatchNorm3d(32),
            nn.ReLU(),
            nn.MaxPool3d(2),
            nn.Conv3d(32, 64, 2, padding=1),
            nn.BatchNorm3d(64),
            nn.ReLU(),
            nn.MaxPool3d(2),
            nn.Flatten(),
        )
    if arch == "cpu":
        stride = 2 if size >= 9 else 1
        return nn.Sequential(
            nn.Conv3d(1, 8, 3, stride=stride),
            nn.ReLU(),
            nn.Conv3d(8, 16, 3, stride=2 if size >= 20 else 1),
            nn.ReLU(),
            nn.Flatten(),
        )
    raise ValueError(f"policy.arch = {arch!r}; allowed: {', '.join(map(repr, ARCHS))}")


def _n_out(trunk: nn.Sequential, size: int) -> int:
    with torch.no_grad():
        return int(trunk(torch.zeros(1, 1, size, size, size)).shape[1])


class VoxelTargetExtractor(BaseFeaturesExtractor):
    """Voxel cube -> conv trunk; ``[p, target in robot frame, history]`` -> dense branch;
    concatenated.

    An asymmetric critic's extractor (``privileged=True``) also reads the critic's own cube
    (``critic_voxels``): its own conv trunk and a linear map add to the dense branch before
    its ReLU. That map starts at zero, so a critic widened from a parent without it computes
    exactly the parent's values until training moves it; the features' width is unchanged.

    :param observation_space: the env's Dict space (keys ``observation``, ``voxels``,
        ``achieved_goal``, ``desired_goal`` and, for a policy with memory, ``history``)
    :param sensor_size: voxels per cube edge
    :param arch: conv trunk, ``cpu`` (default) or ``paper``
    :param vector_dim: width of the dense branch (authors: 256)
    :param critic_sensor_size: voxels per edge of the critic's own cube (0: none)
    :param privileged: whether this extractor reads that cube (the critic's, never the actor's)
    """

    def __init__(
        self,
        observation_space: gym.spaces.Dict,
        sensor_size: int = 11,
        arch: str = "cpu",
        vector_dim: int = 64,
        critic_sensor_size: int = 0,
        privileged: bool = False,
    ) -> None:
        trunk = conv_trunk(arch, sensor_size)
        super().__init__(observation_space, features_dim=_n_out(trunk, sensor_size) + vector_dim)
        self.sensor_size = sensor_size
        self.conv = trunk
        history = observation_space.spaces.get("history")
        self.history_dim = 0 if history is None else int(history.shape[0])
        self.vector = nn.Sequential(nn.Linear(6 + self.history_dim, vector_dim), nn.ReLU())
        self.critic_sensor_size = int(critic_sensor_size) if privileged else 0
        if privileged and not self.critic_sensor_size:
            raise ValueError("VoxelTargetExtractor: privileged=True needs critic_sensor_size > 0")
        if self.critic_sensor_size:
            size = self.critic_sensor_size
            trunk = conv_trunk(arch, size)
            readout = nn.Linear(_n_out(trunk, size), vector_dim)
            nn.init.zeros_(readout.weight)
            nn.init.zeros_(readout.bias)
            self.privileged = nn.Sequential(trunk, readout)

    def forward(self, obs: dict[str, torch.Tensor]) -> torch.Tensor:
        p = obs["observation"]
        local = robot_frame_target(obs["achieved_goal"], obs["desired_goal"], p)
        grid = unpack_bits(obs["voxels"], self.sensor_size)
        vector = [p, local, obs["history"]] if self.history_dim else [p, local]
        dense = self.vector[0](torch.cat(vector, -1))
        if self.critic_sensor_size:
            dense = dense + self.privileged(unpack_bits(obs["critic_voxels"], self.critic_sensor_size))
        return torch.cat([self.conv(grid), self.vector[1](dense)], -1)
