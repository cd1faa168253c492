# `cmake --install BUILD [--prefix P]` (deploy/systemd/README.md): what a lab PC runs, where the
# systemd units expect it. P defaults to /usr/local; SYSCONFDIR is /etc for P = /usr, else P/etc.
#   P/bin                          the services and the fivebar CLI
#   P/lib/systemd/system           one unit per service (and fivebar-execd@.service), P's paths
#   SYSCONFDIR/fivebar             one YAML config per service and cyclonedds.xml (lab.xml): kept
#                                  when already there, so a reinstall never undoes a lab's edits
#   P/share/fivebar                the Cyclone DDS templates, robot and obstacle files
#   P/share/doc/fivebar            the user guides
install(TARGETS fivebar fivebar-envd fivebar-plannerd fivebar-execd fivebar-logd fivebar-bridge
        RUNTIME DESTINATION bin)
install(DIRECTORY cyclonedds robots obstacles DESTINATION share/fivebar)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION share/doc/fivebar)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs DESTINATION share/doc/fivebar)
install(FILES systemd/README.md RENAME systemd.md DESTINATION share/doc/fivebar)
install(FILES security/README.md RENAME security.md DESTINATION share/doc/fivebar)
# Units and configs need the prefix of the install (`--prefix`), known only when it runs.
install(CODE "set(FIVEBAR_DEPLOY_DIR \"${CMAKE_CURRENT_SOURCE_DIR}\")")
install(SCRIPT install_units_and_configs.cmake)
