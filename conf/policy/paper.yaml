# The authors' network: Conv3d(1->32, k2, p1) BN ReLU MaxPool2, Conv3d(32->64, k2, p1) BN ReLU
# MaxPool2 (1728 features for 11^3), vector branch Linear(6->256), merge Linear(256) -> output.
arch: paper
vector_dim: 256
net_arch: [256]
share_features_extractor: false
