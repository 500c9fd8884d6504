# sim_hal: the deterministic simulated world and simulated devices.
pelletcell_add_subdirs(world scanner sweep scan robot modbus cell scanner_stream camera cell_server calibration)
