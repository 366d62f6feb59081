# Sized for CPU training: two strided Conv3d(k3) layers (8, 16 channels) + a 64-unit target
# branch; separate actor and critic trunks (SB3's TD3/DDPG default and the authors' design).
arch: cpu
vector_dim: 64
net_arch: [128, 128]
share_features_extractor: false
