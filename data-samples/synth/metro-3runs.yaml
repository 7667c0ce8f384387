# metro-3runs.yaml — the `polywear synth` spec that makes the sample campaign
# data-samples/campaign/ (schema: docs/synth.md). SYNTHETIC data: the vehicle model
# data-samples/models/metro-lim.yaml simulated (nonlinear Hertz contact, Polach creep forces,
# rigid track with German irregularity) through three station-to-station runs of the
# linear-motor metro, 1, 2 and 6 months after wheel re-profiling, on the same line section
# (the same track realisation), with an 8th/9th-order wheel polygon that grows.
#
# Made with (from the top of the repository; ~60 s on one core):
#   polywear synth data-samples/synth/metro-3runs.yaml -o data-samples/campaign
# The ctest `sample_campaign_reproducible` runs exactly this and compares the result with the
# committed files (check_campaign.sh: campaign.yaml byte for byte, the CSVs per column within
# a tolerance; data-samples/README.md, "Regenerate").
#
# The "truth" a correct analysis or calibration should find (docs/calibration.md):
#   - motor hanger kz = 2.885e7 N/m (the nominal model has 2.774e7: the "true" vehicle is 4 %
#     stiffer), so the motor bounce is at 42.45 Hz instead of the nominal 41.70 Hz
#     (`polywear modes ../models/metro-lim.yaml --set elements.motor_hanger.kz=2.885e7`);
#   - polygon depths below (peak radius deviation): the 8th-order line grows by
#     20 log10(0.050 / 0.012) = 12.4 dB from m01 to m06 (left wheels; right 12.5 dB), the
#     9th by 12.0 dB (right 11.7 dB);
#   - order n excites f = n V / (pi D), D = 0.73 m: at 85 km/h 82.3 Hz (8th) and 92.6 Hz (9th);
#     they meet the motor bounce at 8 V/(pi D) = 42.45 Hz -> 43.8 km/h and 38.9 km/h (9th).
campaign: metro-sample-2026
description: "SYNTHETIC (polywear synth, data-samples/synth/metro-3runs.yaml): metro-lim model with motor_hanger.kz = 2.885e7 N/m, 8th/9th-order polygon growth, Station A - Station B"
vehicle:
  name: "linear-motor metro (model metro-lim, synthetic)"
  # wheel_diameter_m defaults to 2 x the model's wheel_radius: 0.73 m
model:
  file: ../models/metro-lim.yaml   # relative to this file's folder
  # Parameter overrides (pw_model_set_param paths) that make the "true" vehicle.
  set:
    elements.motor_hanger.kz: 2.885e7   # [N/m] 4 % above the nominal 2.774e7
logger:
  fs_hz: 500            # logger sample rate [Hz]
  oversample: 4         # simulated at 4 x 500 = 2 kHz, zero-phase Kaiser FIR low-pass
                        # (flat to 0.8 x 250 Hz, 90 dB at 250 Hz), every 4th sample kept
  noise_seed: 2026      # sensor noise seed of run i: 2026 + i (m01 2026, m02 2027, m06 2028)
simulation:
  contact: polach       # tangential contact: Polach's creep-force model
  rtol: 1.0e-6          # integrator relative tolerance (ARKODE explicit RK, order 5)
  profile_ramp_s: 2.0   # [s] wheel out-of-roundness and track irregularity faded in (C1 ramp)
                        # during the first 2 s of standstill: the vehicle settles on the rail
                        # before the logger's standstill ends, no start-up knock in the data
track:
  irregularity: low     # German spectra, low disturbance (a good metro track), all three
                        # components: vertical level, lateral alignment, cross-level
  seed: 3               # one realisation for all runs: the same line section
  length_m: 2000        # period of the realisation [m], longer than a run (1400 m)
  wavelengths_m: [1, 120]   # wavelength band of the irregularity [m]
speed:
  # Station to station: standstill, 0 -> 85 km/h at 0.9 m/s^2, cruise, brake at 1.0 m/s^2 to
  # a stop 1400 m further, standstill: 89.2 s, 44 609 rows at 500 Hz.
  accel_mps2: 0.9       # traction acceleration [m/s^2]
  brake_mps2: 1.0       # service braking [m/s^2]
  v_max_kmh: 85         # cruise speed [km/h]
  distance_m: 1400      # station distance [m]
  # Standstill before / after the run [s]. A start of motion exactly at one of synth's 1 s
  # chunk ends failed before the creep forces were made continuous at V = 0 (docs/dynamics.md,
  # "Starting and stopping"); 2.5 s is kept so that the committed data stay as they are.
  dwell_start_s: 2.5
  dwell_end_s: 2.5
channels:
  # noise_rms: white sensor noise added after the anti-alias filter, rms in the channel's unit.
  - name: carbody_z
    column: acc_carbody_z
    unit: m/s^2
    sensor: carbody_z     # model sensor: carbody.floor_bogie_1, vertical
    position: "car 1 floor above bogie 1"
    noise_rms: 0.003
  - name: carbody_y
    column: acc_carbody_y
    unit: m/s^2
    sensor: {point: carbody.floor_bogie_1, direction: lateral}
    position: "car 1 floor above bogie 1"
    noise_rms: 0.003
  - name: bogie_z
    column: acc_bogie_z
    unit: m/s^2
    sensor: bogie_frame_z # bogie_frame_1.sensor, vertical
    position: "bogie 1 frame, left side beam at the bogie centre"
    noise_rms: 0.02
  - name: bogie_y
    column: acc_bogie_y
    unit: m/s^2
    sensor: bogie_frame_y
    position: "bogie 1 frame, left side beam at the bogie centre"
    noise_rms: 0.02
  - name: motor_z
    column: acc_motor_z_g
    unit: g               # written in g (9.80665 m/s^2) on purpose: exercises unit conversion
    sensor: motor_z       # motor_1 at (5.5, 0, 0.25) m, vertical
    location: motor
    position: "linear motor of bogie 1, centre"
    noise_rms: 0.002
runs:
  # Wheel indices: 0 = first wheelset left, 1 = its right wheel, ... (8 wheels). Left and right
  # wheels carry the polygon with different depths and phases, as measured wheels do: this
  # also excites roll and lateral motion. r(theta) += depth cos(order theta - phase).
  - name: m01
    date: 2026-02-10
    months_since_reprofiling: 1
    zone: "Station A - Station B"
    wheels:
      - wheel: [0, 2, 4, 6]
        polygon: [{order: 8, depth_mm: 0.012, phase_deg: 0}, {order: 9, depth_mm: 0.008, phase_deg: 70}]
      - wheel: [1, 3, 5, 7]
        polygon: [{order: 8, depth_mm: 0.010, phase_deg: 40}, {order: 9, depth_mm: 0.007, phase_deg: 130}]
  - name: m02
    date: 2026-03-12
    months_since_reprofiling: 2
    zone: "Station A - Station B"
    wheels:
      - wheel: [0, 2, 4, 6]
        polygon: [{order: 8, depth_mm: 0.020, phase_deg: 0}, {order: 9, depth_mm: 0.013, phase_deg: 70}]
      - wheel: [1, 3, 5, 7]
        polygon: [{order: 8, depth_mm: 0.017, phase_deg: 40}, {order: 9, depth_mm: 0.011, phase_deg: 130}]
  - name: m06
    date: 2026-07-09
    months_since_reprofiling: 6
    zone: "Station A - Station B"
    wheels:
      - wheel: [0, 2, 4, 6]
        polygon: [{order: 8, depth_mm: 0.050, phase_deg: 0}, {order: 9, depth_mm: 0.032, phase_deg: 70}]
      - wheel: [1, 3, 5, 7]
        polygon: [{order: 8, depth_mm: 0.042, phase_deg: 40}, {order: 9, depth_mm: 0.027, phase_deg: 130}]
