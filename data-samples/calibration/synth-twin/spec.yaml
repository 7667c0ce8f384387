# spec.yaml — the "true" vehicle of the calibration twin experiment through a synthesised
# campaign: the default metro model with three known parameter factors,
#   elements.motor_hanger.kz   27.74e6 N/m x 0.90 = 24.966e6 N/m
#   bodies.bogie_frame_*.mass  287.2 kg    x 1.07 = 307.304 kg (both frames)
#   elements.primary.kz        1.2e6 N/m   x 1.10 = 1.32e6 N/m
# (nominal values from `polywear modes data-samples/models/metro-lim.yaml --list-params`),
# driven over a random vertical track irregularity so that the PSDs show the bogie and motor
# modes (the polygon alone gives only order lines), three station-to-station runs of 67-68 s
# (206.7 s in all), four channels.
#   polywear synth spec.yaml -o OUTDIR          (about 16 s; run.sh does the whole chain)
# calibration.yaml calibrates the NOMINAL model against the peaks of this campaign.
campaign: synth-twin
description: "metro-lim x (hanger kz 0.90, frame mass 1.07, primary kz 1.10), track irregularity"
vehicle:
  name: "linear-motor metro, twin-experiment truth (synthetic)"
model:
  file: ../../models/metro-lim.yaml
  set:
    elements.motor_hanger.kz: 24966000
    bodies.bogie_frame_1.mass: 307.304
    bodies.bogie_frame_2.mass: 307.304
    elements.primary.kz: 1320000
logger:
  fs_hz: 500
  oversample: 4
  noise_seed: 4711
simulation:
  contact: polach
  rtol: 1.0e-6
track:
  # High-disturbance German vertical spectrum. Wavelengths down to 0.3 m: at 85 km/h that is
  # excitation up to 79 Hz (f = V / lambda) (motor pitch 55.7 Hz, roll 74.5 Hz); the default 1 m would stop at
  # 24 Hz. The realisation is a direct sum (cost ~ (length/lambda_min)^2): keep it short.
  irregularity: high
  # Vertical only: the twin identifies vertical-plane parameters, and the committed peaks.csv
  # was made with the vertical input (the alignment and cross-level of the default would add
  # lateral/roll peaks the calibration does not use).
  components: vertical
  seed: 101
  length_m: 1100        # >= the 1000 m a run covers: no repetition within a run
  wavelengths_m: [0.3, 120]
speed:
  # 0 -> v_max -> 0 between stations 1000 m apart: the sweep in speed smears the wheelbase
  # filter (bounce nulls at f = (2k+1) V / (4a), pitch nulls at k V / (2a), a = 1 m), which at
  # one constant speed shifts the broad, heavily damped frame peaks.
  accel_mps2: 0.9
  brake_mps2: 1.0
  v_max_kmh: 85
  distance_m: 1000
  dwell_s: 0.5
channels:
  # Frame vertical at the model's sensor marker (frame centre, 0.9 m to the left): bounce
  # (and roll); on the frame centre line in x it does not see the pitch.
  - name: bogie_z
    column: acc_bogie_z
    unit: m/s^2
    sensor: bogie_frame_z
    location: bogie_frame
    position: "bogie 1 frame, sensor marker (centre, left side)"
    noise_rms: 0.02
  # Frame longitudinal on the frame's centre line, 0.4 m below its centre of gravity (the
  # frame has no x coordinate: x'' = -0.4 m x pitch'' + 0 x yaw''): the frame pitch alone.
  # A vertical sensor off the centre sees the pitch only merged with the broad, heavily
  # damped bounce (bandwidths 7.7 and 5 Hz, 22.7 and 27.5 Hz): one peak in between.
  - name: bogie_x
    column: acc_bogie_x
    unit: m/s^2
    sensor: {point: bogie_frame_1, at: [5.5, 0.0, 0.2], direction: longitudinal}
    location: bogie_frame
    position: "bogie 1 frame, centre line, 0.4 m below the centre of gravity"
    noise_rms: 0.02
  - name: bogie_y
    column: acc_bogie_y
    unit: m/s^2
    sensor: bogie_frame_y
    location: bogie_frame
    position: "bogie 1 frame, sensor marker"
    noise_rms: 0.02
  # Motor vertical near the front end, off the centre line: bounce, pitch and roll.
  - name: motor_z
    column: acc_motor_z_g
    unit: g
    sensor: {point: motor_1, at: [6.4, 0.3, 0.25], direction: vertical}
    location: motor
    position: "linear motor of bogie 1, front end, 0.3 m left"
    noise_rms: 0.002
runs:
  # Round wheels (no order lines to mistake for modes); three line sections (track seeds)
  # and three top speeds (75, 85, 90 km/h), so the peak estimates of the runs are
  # independent and the wheelbase-filter bias differs from run to run. Avoid top speeds near
  # a null of a target mode: frame pitch 27.9 Hz at 2 a f / k = 100, 67 km/h; motor pitch
  # 55.7 Hz at 100, 80 km/h (hangers +-1.0 m); at 95 km/h the frame pitch all but vanished.
  - {name: s1, zone: "section 1", track_seed: 101, speed: {accel_mps2: 0.9, brake_mps2: 1.0, v_max_kmh: 75, distance_m: 1000, dwell_s: 0.5}}
  - {name: s2, zone: "section 2", track_seed: 202}
  - {name: s3, zone: "section 3", track_seed: 303, speed: {accel_mps2: 0.9, brake_mps2: 1.0, v_max_kmh: 90, distance_m: 1000, dwell_s: 0.5}}
