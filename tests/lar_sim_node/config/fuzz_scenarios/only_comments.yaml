# comments only
# expect: tether: missing required key
# nothing here
# at all
