#-- # Grading Level Criteria Report
#-- EVALUATION DATE: 2026-12-18
#-- EVALUATORS: [TsallisRegistration developers]
#--
#-- ## Compliance level 5 star (AKA ITK main modules, or remote modules that could become core modules)
#--   - [ ] Widespread community dependance
#--   - [ ] Above 90% code coverage
#--   - [ ] CI dashboards and testing monitored rigorously
#--   - [X] Key API features are exposed in wrapping interface
#--   - [ ] All requirements of Levels 4,3,2,1
#--
#-- ## Compliance Level 4 star (Very high-quality code, perhaps small community dependance)
#--   - [X] Meets all ITK code style standards
#--   - [X] No external requirements beyond those needed by ITK proper
#--   - [ ] Builds and passes tests on all supported platforms within 1 month of each core tagged release
#--            - [ ] Windows Shared Library Build with Visual Studio
#--            - [ ] Mac with clang compiller
#--            - [X] Linux with gcc compiler
#--   - [ ] Active developer community dedicated to maintaining code-base
#--   - [ ] 75% code coverage demonstrated for testing suite
#--   - [ ] Continuous integration testing performed
#--   - [X] All requirements of Levels 3,2,1
#--
#-- ## Compliance Level 3 star (Quality beta code)
#--   - [X] API | executable interface is considered mostly stable and feature complete
#--   - [X] 10% C0-code coverage demonstrated for testing suite
#--   - [X] Some tests exist and pass on at least some platform
#--   - [X] All requirements of Levels 2,1
#--
#-- ## Compliance Level 2 star (Alpha code feature API development or niche community/execution environment dependance)
#--   - [X] Compiles for at least 1 niche set of execution environments, and perhaps others
#--   - [X] All requirements of Levels 1
#--
#-- ## Compliance Level 1 star (Pre-alpha features under development and code of unknown quality)
#--   - [X] Code compiles on at least 1 platform
#--
#-- ## Compliance Level 0 star ( Code/Feature of known poor-quality or deprecated status )
#--   - [ ] Code reviewed and explicitly identified as not recommended for use
#--
#-- ### Justification
#       Built and tested with GCC 12 on Debian 12 against Debian's installed ITK 5.2.1 (the project's CI); built
#       with ITK_LEGACY_REMOVE and ITK_FUTURE_LEGACY_REMOVE against ITK v5.4.7 through ITKModuleExternal, its
#       registrations byte-identical to 5.2.1's; against ITK main (6.0 beta) every source file compiles
#       (utilities/check-itk-configurations.sh; README, "ITK versions", says what ran to the end). Formatted with
#       ITK's clang-format settings. Windows and macOS have not been tried and the module has no CI of its own on
#       ITK's releases, hence level 3 and not 4.
#
# Copy this file to ITK's Modules/Remote/ and configure ITK with -DModule_TsallisRegistration=ON. GIT_TAG pins
# the module's commit; -DModule_TsallisRegistration_GIT_TAG=<commit> overrides it.
itk_fetch_module(
  TsallisRegistration
  "Rigid multi-modal registration with Tsallis and Shannon mutual information: the metrics
TsallisMutualInformationImageToImageMetricv4 and NormalizedTsallisMutualInformationImageToImageMetricv4 (q = 1 gives
Shannon MI and Studholme's NMI), the HillClimbingOptimizerv4 and the pre-processing of
Amaral-Silva, Murta-Jr, Azevedo-Marques, Wichert-Ana, Prasath, Studholme:
'Validation of Tsallis Entropy In Inter-Modality Neuroimage Registration'."
  MODULE_COMPLIANCE_LEVEL 3
  GIT_REPOSITORY https://github.com/InsightSoftwareConsortium/ITKTsallisRegistration.git
  GIT_TAG 5de4715dbe06f4b0e9aefeb20a04c3df70323903
  )
