# world.flow: the paper's flow, uniform physics.flow (a/tau) everywhere, no vorticity (the default).
# world/flow=poiseuille: Hagen-Poiseuille flow of the vessel (microbot_rl/world/flow.py).
_target_: microbot_rl.world.flow.FlowParams
kind: uniform
mean_speed: 0.0       # units of v_sp; only with kind: poiseuille
drive: flow           # networks: flow (mean_speed at each inlet) or pressure (inlet_pressure)
inlet_pressure: 0.0   # P / mu (1/tau) held at the inlets with drive: pressure
outlet_pressure: 0.0  # P / mu (1/tau) held at the outlets
