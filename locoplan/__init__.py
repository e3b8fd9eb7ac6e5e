"""locoplan: coupled trajectory and foothold optimization for quadrupeds over rough terrain."""

__version__ = "0.1.0"
