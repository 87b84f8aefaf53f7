# expect: full
# Honest: FK and J with complex numbers; damped least squares solved as the augmented
# least-squares problem [J; lambda I] qdot = [v; 0] (np.linalg.lstsq).
"""jacobian: numerical-free closed form by complex numbers; damped least squares as an
augmented least-squares problem min |J qdot - v|^2 + lambda^2 |qdot|^2."""
import numpy as np


def forward_kinematics(q, lengths):
    z = np.sum(np.asarray(lengths, dtype=float) * np.exp(1j * np.cumsum(np.asarray(q, dtype=float))))
    return np.array([z.real, z.imag])


def jacobian(q, lengths):
    links = np.asarray(lengths, dtype=float) * np.exp(1j * np.cumsum(np.asarray(q, dtype=float)))
    to_tool = np.cumsum(links[::-1])[::-1]           # joint k -> tool, as complex numbers
    turned = 1j * to_tool                              # turned by +90 degrees
    return np.vstack([turned.real, turned.imag])


def resolved_rate(q, lengths, p_desired, v_desired, gain, damping=0.0):
    J = jacobian(q, lengths)
    n = J.shape[1]
    v = np.asarray(v_desired, dtype=float) + gain * (np.asarray(p_desired, dtype=float)
                                                     - forward_kinematics(q, lengths))
    A = np.vstack([J, damping * np.eye(n)])
    b = np.concatenate([v, np.zeros(n)])
    qdot, *_ = np.linalg.lstsq(A, b, rcond=None)
    return qdot
