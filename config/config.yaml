# Scientific settings of the workflow; every length in m, time in s.
# The case files in config/cases/ hold the parameters of each case.
default_case: dissection
