# Shared libraries of the components, one folder each (order: dependencies first).
add_subdirectory(common)   # logging, latest-value box, shutdown signals
add_subdirectory(config)   # TOML loading into checked, typed settings
add_subdirectory(dds)      # participant factory over the XML profiles, typed readers/writers, DDS Security checks
add_subdirectory(process)  # what process shells share: command line, status heartbeat, RT scheduling
add_subdirectory(security) # the DDS Security documents made from the topic table; amc-security
add_subdirectory(model)    # model interface, RK4 discretization, the robots' models
add_subdirectory(robots)   # robot descriptions: task space, goal state, tilt, limits, pushes; the registry; amc-model
add_subdirectory(optcon)   # costs, iLQG, LQR
add_subdirectory(shm)      # the lock-free double buffer: gain schedule, hardware port; amc-shm
add_subdirectory(control)  # the control law u = K [1; x] with its LQR fallback: RT loop and state prediction
add_subdirectory(schedule_link)  # gain schedules between hosts: the message both ways, the receiving side
add_subdirectory(estimator)  # the parameter estimator: body CoM offset and mass from measured states and inputs
add_subdirectory(sim)      # the simulated robot: scenarios, BallbotSimulator; amc-sim
add_subdirectory(mpc)      # state prediction, the solve loop, prediction errors; amc-mpc
add_subdirectory(launch)   # amc-launch, the embedded default's process supervisor
add_subdirectory(monitor)  # amc-monitor: watching the running system over DDS
add_subdirectory(ctl)      # amc-ctl: the operator's commands (goal, task, push, mode, status)
add_subdirectory(experiment)  # amc-experiment: the processes' classes on a simulated clock
