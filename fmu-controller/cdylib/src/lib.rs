fmi2::export_fmu!(fmu_controller::MassController);
