# Local runs (laptop, workstation): every core of the machine; when one case fails the
# others go on, and the failed one is reported with its log.
cores: all
keep-going: true
rerun-incomplete: true
printshellcmds: true
show-failed-logs: true
