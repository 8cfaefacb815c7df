%YAML:1.
 t:f
AAA-
a