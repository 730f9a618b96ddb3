"""Joint tracking with a disturbance observer (DOB), as a Python controller for tvsim.

The same law as the C++ plugin of this example project (../src/dob_controller.h): the
plant is taken to be I0 qdd = tau + w, where w lumps everything the nominal model misses
(the true inertia's variation, friction, external torques). The observer estimates w
without measuring qdd: with z = what - L I0 qd,

    z_dot = -L (z + L I0 qd + tau),    what = z + L I0 qd,

so that what_dot = L (w - what): what follows w with a first-order lag of bandwidth L
[1/s]. It is discretised exactly for the held inputs over one control period h:
z <- e^(-L h) z - (1 - e^(-L h)) (L I0 qd + tau). The control is PD with the nominal
inertia's feed-forward minus the estimate:

    tau = I0 qdd_d - Kp e - Kd e_dot - what,   e = q - q_d,   q_d = amplitude sin(2 pi frequency t)

on joint 1 of the plant (other joints get zero torque).

Parameters (from the scene's controller element, or the test's params): I0 [kg m^2],
L [1/s] (default 200), Kp [N m/rad], Kd [N m s/rad], amplitude [rad] (0.5), frequency
[Hz] (0.5), transient [s] (0.5). Log channels <name>.e1 [rad], <name>.tau1 [N m],
<name>.what [N m]; metrics <name>.e1_rms and <name>.e1_peak [rad] after the transient.
"""
import math

import numpy as np

import tvsim


class DobController(tvsim.Controller):
    def init(self, ctx):
        p = ctx.params
        self.name = ctx.name
        self.I0 = p.positive("I0")
        self.L = p.positive("L", 200.0)
        self.kp = p.number("Kp")
        self.kd = p.number("Kd")
        self.amp = p.number("amplitude", 0.5)
        self.freq = p.number("frequency", 0.5)
        self.transient = p.non_negative("transient", 0.5)
        self.h = ctx.period
        dof = ctx.plant.dof()
        if dof < 1:
            p.fail("I0", "the plant has no joint to drive")
        self.cmd = np.zeros(dof)
        ctx.channels.add(self.name + ".e1", "rad", lambda: self.e)
        ctx.channels.add(self.name + ".tau1", "N m", lambda: self.tau)
        ctx.channels.add(self.name + ".what", "N m", lambda: self.what)

    def reset(self):
        self.z = self.what = self.e = self.tau = self.qd_prev = 0.0
        self.started = False
        self.e_sq = self.e_peak = 0.0
        self.n = 0

    def update(self, t, plant):
        q, qd = plant.q()[0], plant.qd()[0]
        if not self.started:
            self.z = -self.L * self.I0 * qd  # what(0) = 0
            self.started = True
        else:
            # one exact step of the observer over the period just held
            a = math.exp(-self.L * self.h)
            self.z = a * self.z - (1.0 - a) * (self.L * self.I0 * self.qd_prev + self.tau)
        self.what = self.z + self.L * self.I0 * qd
        w = 2.0 * math.pi * self.freq
        qdes, qddes, qdddes = self.amp * math.sin(w * t), self.amp * w * math.cos(w * t), -self.amp * w * w * math.sin(w * t)
        self.e = q - qdes
        self.tau = self.I0 * qdddes - self.kp * self.e - self.kd * (qd - qddes) - self.what
        self.cmd[0] = self.tau
        plant.set_joint_torques(self.cmd)
        self.qd_prev = qd
        if t >= self.transient - 1e-12:
            self.e_sq += self.e * self.e
            self.e_peak = max(self.e_peak, abs(self.e))
            self.n += 1

    def finish(self, metrics):
        metrics.set(self.name + ".e1_rms", math.sqrt(self.e_sq / self.n) if self.n else math.nan, "rad")
        metrics.set(self.name + ".e1_peak", self.e_peak, "rad")
