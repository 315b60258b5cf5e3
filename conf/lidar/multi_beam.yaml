# An N-beam LiDAR at the camera centre: vertical FOV 26.9 deg * N / 64, 0.08 deg azimuth steps.
_target_: lc_active.sensors.lidar.multi_beam_lidar
num_beams: 16
azimuth_resolution_deg: 0.08
max_range_m: 80.0
