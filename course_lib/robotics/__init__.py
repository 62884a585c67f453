"""Small, honest simulations of the thesis's chapter-4 case studies (helicopter, weightlifter, quadruped, balancing)."""
