# Local profile (pass --workflow-profile workflow/profiles/default): a 2-core workstation.
# Each engine run takes config engine.threads cores (1 in the default sweep: two runs at a time).
cores: 2
printshellcmds: true
show-failed-logs: true
rerun-incomplete: true
