# Windstärke
name: latin1
