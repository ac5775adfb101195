"""gyrosim - host-side reference harness of gyrokit.

Reference models written from the papers (cvg, tfg, fm, ...), simulators, the ctypes binding
to the C library (binding, cbind_*), the CAN bridge and plots. Reference modules never call
the C library; only ``binding`` and ``cbind_*`` modules do.
"""

__version__ = "0.1.0"
