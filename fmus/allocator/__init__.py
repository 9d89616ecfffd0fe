"""Static allocator: the fallback of eqs (13)-(14), n_ref = C^-1(B^+ tau_d)."""
