"""tvsim's built-in joint PD ("pd", controllers/basic/pd.cc) written again in Python, for
the tests that compare the two: the same parameters, read from the scene's element, the
same arithmetic in the same order, and the same log channels."""
import math

import numpy as np

import tvsim


def _vector(params, name, n, default=None):
    if default is not None and not params.has(name):
        return np.full(n, default)
    v = params.vector(name)
    return np.full(n, v[0]) if len(v) == 1 else v


class PythonPD(tvsim.Controller):
    def init(self, ctx):
        p = ctx.params
        self.name = ctx.name
        dof = ctx.plant.dof()
        self.joints = [int(j) - 1 for j in p.string("joints").split()] if p.has("joints") else list(range(dof))
        n = len(self.joints)
        self.kp = _vector(p, "Kp", n)
        self.kd = _vector(p, "Kd", n, 0.0)
        self.inertia = _vector(p, "inertia", n, 0.0)
        self.ff = _vector(p, "feedforward", n, 0.0)
        self.offset = _vector(p, "offset", n, 0.0)
        self.amplitude = _vector(p, "amplitude", n, 0.0)
        self.frequency = _vector(p, "frequency", n, 0.0)
        self.phase = _vector(p, "phase", n, 0.0)
        self.e = np.zeros(n)
        self.tau = np.zeros(n)
        self.tau_full = np.zeros(dof)
        self.calls = 0
        for j, i in enumerate(self.joints):
            ctx.channels.add(f"{self.name}.e{i + 1}", "rad", lambda j=j: self.e[j])
            ctx.channels.add(f"{self.name}.tau{i + 1}", "N m", lambda j=j: self.tau[j])

    def update(self, t, plant):
        q_all, qd_all = plant.q(), plant.qd()
        for j, i in enumerate(self.joints):
            if self.amplitude[j] == 0.0:
                qdes, qddes, qdddes = self.offset[j], 0.0, 0.0
            else:
                w = 2.0 * math.pi * self.frequency[j]
                a = w * t + self.phase[j]
                qdes = self.offset[j] + self.amplitude[j] * math.sin(a)
                qddes = self.amplitude[j] * w * math.cos(a)
                qdddes = -self.amplitude[j] * w * w * math.sin(a)
            self.e[j] = q_all[i] - qdes
            self.tau[j] = -(self.kp[j] * self.e[j]) - self.kd[j] * (qd_all[i] - qddes) + self.inertia[j] * qdddes + self.ff[j]
            self.tau_full[i] = self.tau[j]
        plant.set_joint_torques(self.tau_full)
        self.calls += 1
