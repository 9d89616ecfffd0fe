"""The rest-to-rest motion profile shared by the vehicle's path (section 3.4) and the arm's moves."""
from .jit import kernel


@kernel
def smooth_step(tau):
    """Quintic rest-to-rest profile s = 10 tau^3 - 15 tau^4 + 6 tau^5 on [0, 1] and its first two
    derivatives in tau; tau is clipped, so s is 0 before and 1 after with zero derivatives."""
    tau = 0.0 if tau < 0.0 else (1.0 if tau > 1.0 else tau)
    t2 = tau * tau
    one = 1.0 - tau
    return (t2 * tau * (10.0 - 15.0 * tau + 6.0 * t2),
            30.0 * t2 * one * one,
            60.0 * tau * one * (1.0 - 2.0 * tau))
