name: Wohnung über dem Café
rooms: [Küche, Flur, 書斎, Salle de bain]
doors:
  - [Flur, Küche]
  - [Flur, 書斎]
  - [Flur, Salle de bain]
dusty: [書斎]
