# production_control
