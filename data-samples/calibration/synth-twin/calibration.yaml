# calibration.yaml — calibrate the NOMINAL metro model (../../models/metro-lim.yaml) against
# the PSD peaks of the synthesised campaign of spec.yaml, whose "true" vehicle has
#   motor_hanger_kz x 0.90, frame_mass x 1.07, primary_kz x 1.10.
# peaks.csv was made (run.sh does it all) with
#   polywear synth spec.yaml -o OUT
#   polywear peaks OUT/campaign.yaml -c bogie_z -c bogie_x -c bogie_y -c motor_z \
#       --fmin 16 --fmax 70 --nperseg 2048 --prominence-db 8 -o peaks.csv
# Targets are assigned automatically from each channel's body and direction (below): a peak
# goes to the nearest mode within 20 % (assignment.window) that has >= 20 % of its kinetic energy in that body's
# coordinates seen by that direction; peaks a channel sees only through the structure (the
# motor bounce on the frame) are dropped with a warning. Results: README.md here and
# docs/calibration.md, "Twin experiment through a synthesised campaign".
calibration: synth-twin
description: "nominal metro-lim vs the peaks of a synthesised campaign (twin experiment)"
model: ../../models/metro-lim.yaml

peaks:
  file: peaks.csv
  channels: [bogie_z, bogie_x, bogie_y, motor_z]
  fmin_hz: 16           # below: wheelbase-filter lobes of the track input, not modes (README)
  fmax_hz: 60           # motor pitch is 55.7 Hz; a spurious 67 Hz motor_z peak (one seed)
                        # would reach the 58.3 Hz nominal motor pitch
  min_prominence_db: 8

channels:
  bogie_z: {sensor: bogie_frame_z}          # the model sensor: its row has no pitch term
  bogie_x: {body: "bogie_frame_*", direction: longitudinal}
  bogie_y: {body: "bogie_frame_*", direction: lateral}
  motor_z: {body: "motor_*", direction: vertical}

parameters:
  - {name: motor_hanger_kz, path: elements.motor_hanger.kz, bounds: [0.5, 2.0]}
  - {name: frame_mass, path: "bodies.bogie_frame_*.mass", bounds: [0.5, 2.0]}
  - {name: primary_kz, path: elements.primary.kz, bounds: [0.5, 2.0]}

optimizer:
  global_max_evals: 600
  local_max_evals: 600
  seed: 20261213

assignment:
  window: 0.2           # |f/f_t - 1| <= 0.2 (default 0.3: a 46 Hz bogie_x peak reached the
                        # 32.5 Hz frame yaw, which nothing here excites)
