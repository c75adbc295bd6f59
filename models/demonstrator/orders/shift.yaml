# A longer run: three types, two changeovers.
orders:
  - {type: bracket, count: 8}
  - {type: bent_tube, count: 6}
  - {type: plate, count: 4}
