# Install-time part of deploy/CMakeLists.txt: the systemd units with the paths of the prefix given
# to `cmake --install`, and the configs where those units read them.
set(prefix "${CMAKE_INSTALL_PREFIX}")
if(prefix STREQUAL "/usr")
  set(sysconfdir /etc)
else()
  set(sysconfdir ${prefix}/etc)
endif()
set(FIVEBAR_BINDIR ${prefix}/bin)
set(FIVEBAR_CONFDIR ${sysconfdir}/fivebar)
set(FIVEBAR_DOCDIR ${prefix}/share/doc/fivebar)
set(FIVEBAR_DEFAULTS ${sysconfdir}/default/fivebar)
set(root "$ENV{DESTDIR}")
set(unit_dir ${root}${prefix}/lib/systemd/system)

foreach(service envd plannerd execd logd bridge)
  set(unit ${unit_dir}/fivebar-${service}.service)
  message(STATUS "Installing: ${unit}")
  configure_file(${FIVEBAR_DEPLOY_DIR}/systemd/fivebar-${service}.service.in ${unit} @ONLY)
endforeach()
# A second robot's executor: `systemctl enable --now fivebar-execd@rp5ah` reads execd-rp5ah.yaml.
file(READ ${unit_dir}/fivebar-execd.service unit_text)
string(REPLACE "executor of one robot" "executor of robot %i" unit_text "${unit_text}")
string(REPLACE "/execd.yaml" "/execd-%i.yaml" unit_text "${unit_text}")
message(STATUS "Installing: ${unit_dir}/fivebar-execd@.service")
file(WRITE ${unit_dir}/fivebar-execd@.service "${unit_text}")

# Source in deploy/, name in SYSCONFDIR/fivebar.
set(configs config/envd.yaml envd.yaml config/plannerd.yaml plannerd.yaml config/execd.yaml
            execd.yaml config/logd.yaml logd.yaml config/bridge.yaml bridge.yaml cyclonedds/lab.xml
            cyclonedds.xml)
while(configs)
  list(POP_FRONT configs source name)
  set(target ${root}${FIVEBAR_CONFDIR}/${name})
  if(EXISTS ${target})
    message(STATUS "Kept: ${target} (already there)")
  else()
    message(STATUS "Installing: ${target}")
    configure_file(${FIVEBAR_DEPLOY_DIR}/${source} ${target} COPYONLY)
  endif()
endwhile()
