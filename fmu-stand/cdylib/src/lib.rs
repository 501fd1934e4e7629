fmi2::export_fmu!(fmu_stand::ThrustStand);
