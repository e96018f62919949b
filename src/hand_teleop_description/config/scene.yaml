# ur5_sim scene: the cell layout. Positions in base_link (REP-103: x forward, z up, origin at
# the robot base on the table top); the robot is bolted to the table top.
table_height: 0.75             # m, table top above the floor
q0: [-0.1269, -1.3317, 2.3919, -1.1109, 1.5452, 0.1324]   # rad, initial joints (the authors' Q0), shoulder_pan..wrist_3
canister_xy: [0.60, 0.25]      # m, canister centre (x, y) on the table
canister_yaw: 0.0              # rad, canister rotation about z
canister_radius: 0.033         # m (66 mm diameter)
canister_height: 0.115         # m
canister_mass: 0.02            # kg, empty aluminium can
canister_friction: 0.8         # Coulomb friction coefficient (unitless)
place_target_xyz: [0.50, -0.20, 0.0575]   # m, where the canister should be put down (its centre)
