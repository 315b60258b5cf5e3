# The paper's single-beam LiDAR: horizontal, 0.3 m below the camera, 0.4 deg azimuth steps, 80 m.
_target_: lc_active.sensors.lidar.single_beam_lidar
origin_y_m: 0.3
azimuth_resolution_deg: 0.4
max_range_m: 80.0
