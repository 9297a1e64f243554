"""jsph: a JAX-vectorised, differentiable weakly compressible SPH solver for water waves."""

__version__ = "0.1.0"
