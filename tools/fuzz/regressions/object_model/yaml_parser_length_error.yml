%YAML:1.0
---
format:!opencv-matr@x
   rows: 4
   cols: 2
   dt: f
   :!dt a!abinary |
      MWYgICAgICAgI~AgICAgICAgICAgICAgAAAAAAAAAAAAAKJ4AAAAAAAAokMAAF9D
 Jx87Ih8bBHAIA
