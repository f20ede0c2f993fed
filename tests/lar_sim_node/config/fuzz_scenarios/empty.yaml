# an empty file
# expect: tether: missing required key
