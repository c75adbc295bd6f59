# A short order list: six workpieces of two types, with a changeover between them.
orders:
  - {type: bracket, count: 4}
  - {type: bent_tube, count: 2}
