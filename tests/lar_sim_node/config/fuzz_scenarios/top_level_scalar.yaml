# a word at the top
# expect: expected a mapping of keys at the top, got str
just some words
