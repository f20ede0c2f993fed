# a list at the top
# expect: expected a mapping of keys at the top, got list
- tether
- wind
