# supervisor: arrives with the running-system issues.
