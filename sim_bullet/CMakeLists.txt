# sim_bullet
