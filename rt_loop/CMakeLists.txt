# rt_loop: arrives with the running-system issues.
