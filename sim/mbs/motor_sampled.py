"""The Exudyn items of sampled motor wheels (wheel model 'motor', ``motor_coupling = 'sampled'``;
physics in sim.dynamics.motor_sampled).

* One ``ObjectGenericODE2`` over [frame node (6), modal node (n_m)] with constant matrices within a
  step: the skew damping D(p) (gyroscopic terms of the rotors' momenta), the stiffness K(tau) and
  the force f0(tau) (the motors' reaction on the housings). All C++ during the Newton iterations.
* Exudyn's post-step user function advances the rotors' momenta (`SampledMotorLoop.advance`: the
  motor law at the converged state, p by the trapezoidal rule) and writes the next step's D, K, f0
  with ``SetObjectParameter``; the pre-step user function writes the first step's (the
  initial accelerations use the matrices of t = 0). A speed command written by a controller
  (``law.command.sampler``) sees the converged modal coordinates first, as in the implicit model.
* No spin node: the speed output psi_dot_i and the momenta are the loop's records, one per step
  (``wheel_records``), the same times as the sensors.
"""
from __future__ import annotations

import exudyn.itemInterface as eii
import numpy as np

from gyroshape.sim.dynamics.motor_sampled import SampledMotorLoop, sample_steps, sampled_operators


def add_sampled_motor_items(mbs, model, body, node_frame) -> dict:
    """Add the coupling object and the step callbacks of sampled motor wheels (before Assemble).

    The rotor loop needs the integrator step: sim.mbs.solver.simulate calls the returned
    ``configure(step, n_steps)`` before solving (it writes the matrices of t = 0).

    Parameters
    ----------
    mbs : exudyn MainSystem
    model : sim.dynamics.model.SpacecraftModel
        With ``wheels`` of model 'motor', coupling 'sampled', ``mode_shapes`` and the initial state.
    body, node_frame : exudyn indices of the FFRF body and its frame node.

    Returns
    -------
    dict with 'coupling_object', 'configure' (callable(step (s), n_steps)), 'wheel_records'
    (callable: the loop's records), 'callbacks'.
    """
    law = model.wheels.motors
    ops = sampled_operators(model.wheels, model.mode_shapes)
    node_modal = mbs.GetObject(body)["nodeNumbers"][1]
    n = 6 + ops.n_modes
    obj = mbs.AddObject(eii.ObjectGenericODE2(
        nodeNumbers=[node_frame, node_modal], dampingMatrix=np.zeros((n, n)),
        stiffnessMatrix=np.zeros((n, n)), forceVector=np.zeros(n), visualization=eii.VObjectGenericODE2(show=False)))
    sampler = getattr(law.command, "sampler", None)   # a controller writing the command (SpeedSchedule)
    state: dict = {}

    def write(matrices):
        d, k, f = matrices
        mbs.SetObjectParameter(obj, "dampingMatrix", d)
        if k is not None:   # the torque terms change at control samples only
            mbs.SetObjectParameter(obj, "stiffnessMatrix", k)
            mbs.SetObjectParameter(obj, "forceVector", f)

    def configure(step: float, n_steps: int) -> None:  # noqa: ARG001 (the records grow per step)
        loop = SampledMotorLoop(ops, law, step, sample_steps(model.wheels, step))
        # global ODE2 indices (after Assemble): omega = frame velocities 3..5, eta = modal coordinates
        frame0, modal0 = mbs.GetNodeODE2Index(node_frame), mbs.GetNodeODE2Index(node_modal)
        state["omega"] = np.arange(frame0 + 3, frame0 + 6)
        state["eta"] = np.arange(modal0, modal0 + ops.n_modes)
        initial, first = loop.start(0.0, model.initial_omega_B, model.initial_eta, model.initial_eta_dot,
                                    law.initial_speeds())
        write(initial)
        state.update(loop=loop, pending=first)

    def post_step(mbs_, t):  # after every converged step: controller, rotors, next step's matrices
        loop = state.get("loop")
        if loop is None:
            raise RuntimeError("sampled motor wheels: configure(step, n_steps) was not called before solving")
        if t <= loop.last_time:   # Exudyn calls it once at the initial time, after the initial accelerations
            if state["pending"] is not None:   # the first step's matrices
                write(state["pending"])
                state["pending"] = None
            return True
        data = mbs_.systemData
        eta = data.GetODE2Coordinates()[state["eta"]]
        if sampler is not None:
            sampler(t, eta)
        velocities = data.GetODE2Coordinates_t()
        write(loop.advance(t, velocities[state["omega"]], eta, velocities[state["eta"]]))
        return True

    mbs.SetPostStepUserFunction(post_step)
    return {"coupling_object": obj, "configure": configure,
            "wheel_records": lambda omega_B, eta, eta_dot: state["loop"].records(omega_B, eta, eta_dot),
            "callbacks": [post_step, configure]}
