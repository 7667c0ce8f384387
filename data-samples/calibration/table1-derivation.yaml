# table1-derivation.yaml — how the [derived] bogie-frame values of metro-lim.yaml were found
# for wheelsets with lateral and yaw DOFs: the four Table 1 frame modes
# of Fu, Bruni & Luo (roll 11.1, bounce 22.0, yaw 32.5, lateral 33.2 Hz) as exact targets,
# one parameter per target (docs/modes.md, "Model building"). Run on the committed model it
# finds factors within 0.1 % of 1 (its values are this solution rounded to 4 digits);
# tests/cli/test_calibrate.sh checks that. The derivation itself started from the guided-
# wheelset values (frame ixx 1349 kg m^2, primary kx 8.0 MN/m, ky 1.633 MN/m, dofs changed
# to [y, z, roll, yaw]: yaw 42.0 Hz, lateral 33.76, roll 11.04) and took 72 BOBYQA
# evaluations to J = 4e-17. Why kx and not the frame's izz carries the yaw target: the frame
# keeps the label of its yaw mode only while izz < ~2 x the wheelset izz (docs/modes.md).
calibration: table1-derivation
description: "metro-lim bogie frame: Table 1 frame modes with wheelset lateral/yaw DOFs"
model: ../models/metro-lim.yaml

parameters:
  - {name: frame_mass, path: "bodies.bogie_frame_*.mass", bounds: [0.5, 2.0]}
  - {name: frame_ixx, path: "bodies.bogie_frame_*.ixx", bounds: [0.5, 2.0]}
  - {name: primary_kx, path: elements.primary.kx, bounds: [0.2, 2.0]}
  - {name: primary_ky, path: elements.primary.ky, bounds: [0.25, 4.0]}

targets:
  # The nearest of each in-phase / anti-phase pair (1e-4 apart) at the start.
  - {name: frame_roll, frequency_hz: 11.1, mode: bogie_frame_1.roll}
  - {name: frame_bounce, frequency_hz: 22.0, mode: bogie_frame_1.bounce}
  - {name: frame_yaw, frequency_hz: 32.5, mode: bogie_frame_1.yaw}
  - {name: frame_lateral, frequency_hz: 33.2, mode: bogie_frame_1.lateral}

optimizer:
  global: none          # a local solve: the start is close and the targets are exact
  local: LN_BOBYQA
  local_max_evals: 3000
  xtol_rel: 1.0e-12
  seed: 20261213
