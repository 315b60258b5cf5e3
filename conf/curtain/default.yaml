# Light-curtain simulator options (lc_active.sensors.curtain.CurtainSimulator); the device comes from `sensor`.
intensity_threshold: 0.19607843137254902   # 50 / 255, as in the paper
max_height_m: 2.0                           # drop returns more than 2 m above the camera
return_position: curtain                    # curtain (what a device reports) | scene
enforce_limits: true                        # execute the galvo within its limits (false = original "realise anything")
