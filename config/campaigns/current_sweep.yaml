# Campaign spec (ros2 run ship_lab campaign config/campaigns/current_sweep.yaml):
# the paper's straight legs under currents from every direction, two starts, five laws.
base: paper_straight          # scenario name or path; every run starts from its values
sampling: grid                # grid: every combination | random: `samples` seeded draws
time_limit: 1500.0            # [s] sim time per run
axes:                         # any of: x0 y0 psi0_deg current_speed current_direction_deg
                              # delta model_variant path_type guidance_law
  current_speed: [0.0, 0.2, 0.3, 0.4]            # [m/s]
  current_direction_deg: [0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0]  # toward
  psi0_deg: [26.0, 150.0]
  guidance_law: [vector_field, los, ilos, alos, nelson]
