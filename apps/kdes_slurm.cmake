# The Slurm recipes (scripts/slurm/: submit scripts and the sbatch scripts they submit),
# installed with the tools that they run: <prefix>/share/kdes/slurm/ (docs/cli.md, "Slurm").
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scripts/slurm/ DESTINATION ${CMAKE_INSTALL_DATADIR}/kdes/slurm
  USE_SOURCE_PERMISSIONS FILES_MATCHING PATTERN "*.sh" PATTERN "*.sbatch")
