"""The verification battery (``lucy verify``): standard problems against exact or reference
solutions at several resolutions, with L1 norms, convergence orders and pass/fail bounds."""
